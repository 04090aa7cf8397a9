#!/usr/bin/python3
"""damaged_stacks.py LBDEM [MPIEXEC] [CASES]: damaged or inconsistent 3D image stacks are refused.

A good stack of a few spheres is written by other programs (nibabel, pydicom, tifffile, PIL), and
then damaged the ways users met: a corrupt PNG slice, a truncated NIfTI (.nii and .nii.gz) or a
header declaring far more voxels than the file holds, a voxel size of 0, NaN, inf, 1e30 or 1e-30
in a NIfTI header or a DICOM PixelSpacing of 0\\0, NaN or inf voxels in a float NIfTI, a DICOM
series with a slice lacking pixel data, a truncated slice or all slices at one position, a
truncated multi-page TIFF, a header-only / offset-past-end / negative-dimension NIfTI, a path that
does not exist. Each must be refused by `lbdem image-packing` with exit status 2 and exactly one
line on stderr, `lbdem: error: ...`, naming the file (the slice, for a series) and the reason;
never read as zeros. The good stacks are read (so a check does not pass for a stack refused
whatever it holds). With CASES, `lbdem check` and `lbdem run` on a 3D case with
packing.source = "image" refuse the corrupt PNG slice the same way, and with MPIEXEC so does
`mpirun -np 2 lbdem run`. A header declaring 190 M voxels is refused under a 1 GiB address-space
limit (the data is sized against the header before anything is allocated).

Exit status 0 when all pass, 1 otherwise.
"""
import gzip
import os
import resource
import shutil
import struct
import subprocess
import sys
import tempfile

import numpy as np

NX, NY, NZ = 40, 36, 30
VOXEL_MM = 0.25
SPHERES = [((12.0, 12.0, 10.0), 6.0), ((27.0, 13.0, 12.0), 6.5), ((14.0, 25.0, 20.0), 6.0),
           ((28.0, 25.0, 19.0), 5.5)]


def volume():
    """uint8 [k, j, i]: spheres bright (230) on a dark pore (25), smooth edges."""
    k, j, i = np.meshgrid(np.arange(NZ) + 0.5, np.arange(NY) + 0.5, np.arange(NX) + 0.5,
                          indexing="ij")
    g = np.zeros((NZ, NY, NX))
    for (x, y, z), r in SPHERES:
        d = np.sqrt((i - x) ** 2 + (j - y) ** 2 + (k - z) ** 2)
        g = np.maximum(g, np.clip(r + 0.5 - d, 0.0, 1.0))
    return np.round(25 + 205 * g).astype(np.uint8)


# --- writers -----------------------------------------------------------------------------------

def write_nifti(path, data, spacing=(VOXEL_MM,) * 3, dtype=None):
    import nibabel as nib
    arr = np.ascontiguousarray(data.transpose(2, 1, 0))
    if dtype is not None:
        arr = arr.astype(dtype)
    image = nib.Nifti1Image(arr, np.diag([VOXEL_MM] * 3 + [1.0]))
    image.header.set_xyzt_units("mm")
    image.header["pixdim"][1:4] = spacing
    image.header.set_sform(None, code=0)
    image.header.set_qform(None, code=0)
    nib.save(image, path)
    return path


def write_png_slices(folder, data):
    from PIL import Image
    os.mkdir(folder)
    for k in range(data.shape[0]):
        Image.fromarray(data[k], mode="L").save(os.path.join(folder, "slice_%d.png" % (k + 1)))
    return folder


def write_tiff(path, data):
    import tifffile
    tifffile.imwrite(path, data, photometric="minisblack")
    return path


def write_dicom(folder, data, spacing="good", positions="good", damage=None):
    """A CT series, one file per slice; damage = (slice, "nopixels" | "truncated")."""
    import pydicom
    from pydicom.dataset import Dataset, FileDataset, FileMetaDataset
    from pydicom.uid import ExplicitVRLittleEndian, generate_uid
    ct = "1.2.840.10008.5.1.4.1.1.2"
    os.mkdir(folder)
    study, series, frame = generate_uid(), generate_uid(), generate_uid()
    names = []
    for k in range(data.shape[0]):
        meta = FileMetaDataset()
        meta.MediaStorageSOPClassUID = ct
        meta.MediaStorageSOPInstanceUID = generate_uid()
        meta.TransferSyntaxUID = ExplicitVRLittleEndian
        meta.ImplementationClassUID = pydicom.uid.PYDICOM_IMPLEMENTATION_UID
        path = os.path.join(folder, "slice%03d.dcm" % k)
        ds = FileDataset(path, Dataset(), file_meta=meta, preamble=b"\0" * 128)
        ds.is_little_endian, ds.is_implicit_VR = True, False
        ds.SOPClassUID = ct
        ds.SOPInstanceUID = meta.MediaStorageSOPInstanceUID
        ds.StudyInstanceUID, ds.SeriesInstanceUID, ds.FrameOfReferenceUID = study, series, frame
        ds.Modality = "CT"
        ds.PatientName, ds.PatientID = "packed^bed", "lbdem-test"
        ds.StudyID, ds.SeriesNumber, ds.InstanceNumber = "1", 1, k + 1
        ds.ImagePositionPatient = [0.0, 0.0, (k * VOXEL_MM) if positions == "good" else 0.0]
        ds.ImageOrientationPatient = [1, 0, 0, 0, 1, 0]
        ds.PixelSpacing = [VOXEL_MM, VOXEL_MM] if spacing == "good" else [0, 0]
        ds.SliceThickness = VOXEL_MM
        ds.Rows, ds.Columns = data.shape[1], data.shape[2]
        ds.SamplesPerPixel = 1
        ds.PhotometricInterpretation = "MONOCHROME2"
        ds.BitsAllocated, ds.BitsStored, ds.HighBit, ds.PixelRepresentation = 8, 8, 7, 0
        ds.RescaleIntercept, ds.RescaleSlope = 0, 1
        if not (damage and damage[0] == k and damage[1] == "nopixels"):
            ds.PixelData = np.ascontiguousarray(data[k]).tobytes()
        ds.save_as(path, write_like_original=False)
        if damage and damage[0] == k and damage[1] == "truncated":
            size = os.path.getsize(path)
            with open(path, "r+b") as f:
                f.truncate(size - data.shape[1] * data.shape[2] // 2)
        names.append(path)
    return folder, names


def truncate(path, keep):
    with open(path, "r+b") as f:
        f.truncate(keep)


def gz_truncated(src, dst, fraction):
    """dst: src (a .nii) gzipped with only the first fraction of its bytes."""
    with open(src, "rb") as f:
        raw = f.read()
    with gzip.open(dst, "wb") as f:
        f.write(raw[:int(len(raw) * fraction)])
    return dst


def nifti_header(size, vox_offset=352.0, datatype=2, bitpix=8, pixdim=(VOXEL_MM,) * 3):
    """A bare NIfTI-1 single-file header (348 bytes + 4 of extension flag)."""
    h = bytearray(352)
    struct.pack_into("<i", h, 0, 348)
    struct.pack_into("<8h", h, 40, len(size), *size, *([1] * (7 - len(size))))
    struct.pack_into("<h", h, 70, datatype)
    struct.pack_into("<h", h, 72, bitpix)
    struct.pack_into("<8f", h, 76, 1.0, *pixdim, *([1.0] * (7 - len(pixdim))))
    struct.pack_into("<f", h, 108, vox_offset)
    struct.pack_into("<f", h, 112, 1.0)  # scl_slope
    h[123] = 2  # xyzt_units: mm
    h[344:348] = b"n+1\0"
    return bytes(h)


# --- running -----------------------------------------------------------------------------------

def limit_memory():
    resource.setrlimit(resource.RLIMIT_AS, (1 << 30, 1 << 30))


def run(command, memory_limit=False):
    return subprocess.run(command, capture_output=True, text=True, timeout=120,
                          preexec_fn=limit_memory if memory_limit else None)


class Checks:
    def __init__(self):
        self.failures = []

    def record(self, name, ok, detail):
        print("%-44s %s%s" % (name, "ok" if ok else "FAILED", "" if ok else ": " + detail))
        if not ok:
            self.failures.append(name)

    def refused(self, name, command, names, words, memory_limit=False, mpi=False):
        """exit 2, one line `lbdem: error: ...` containing each of names and words. Under
        mpirun (mpi) the line is lbdem's one line among mpirun's own report of the exit status,
        and no process may die on a signal or call MPI_Abort."""
        r = run(command, memory_limit)
        lines = r.stderr.splitlines()
        if "ITK ERROR" in r.stderr or "ITK only" in r.stderr:
            lines.append("(ITK's own words)")
        ours = [line for line in lines if line.startswith("lbdem")]
        text = ours[0] if ours else ""
        missing = [w for w in list(names) + list(words) if w.lower() not in text.lower()]
        clean = len(lines) == 1 if not mpi else not any(
            w in r.stderr for w in ("signal", "MPI_ABORT", "Aborted"))
        ok = (r.returncode == 2 and len(ours) == 1 and clean
              and text.startswith("lbdem: error: ") and not missing)
        self.record(name, ok, "exit %d, stderr %r%s" % (
            r.returncode, r.stderr[-1500:], ", missing %s" % missing if missing else ""))
        if ok:
            print("    " + text)

    def accepted(self, name, command):
        r = run(command)
        self.record(name, r.returncode == 0, "exit %d, stderr %r" % (r.returncode, r.stderr))


def main():
    if len(sys.argv) not in (2, 3, 4):
        sys.exit("usage: damaged_stacks.py LBDEM [MPIEXEC] [CASES]")
    lbdem = sys.argv[1]
    mpiexec = sys.argv[2] if len(sys.argv) > 2 and sys.argv[2] else None
    cases = sys.argv[3] if len(sys.argv) > 3 else None
    data = volume()
    c = Checks()
    with tempfile.TemporaryDirectory() as tmp:
        def T(*p):
            return os.path.join(tmp, *p)

        def pack(stack, pixel=True):
            cmd = [lbdem, "image-packing", stack, "--out", T("out.csv")]
            return cmd + (["--pixel-size", "2.5e-4"] if pixel else [])

        # Good stacks: read.
        good_png = write_png_slices(T("png"), data)
        good_nii = write_nifti(T("good.nii"), data)
        good_niigz = write_nifti(T("good.nii.gz"), data)
        good_tif = write_tiff(T("good.tif"), data)
        good_dcm, _ = write_dicom(T("dicom"), data)
        c.accepted("good PNG slices", pack(good_png))
        c.accepted("good NIfTI", pack(good_nii, False))
        c.accepted("good NIfTI .gz", pack(good_niigz, False))
        c.accepted("good multi-page TIFF", pack(good_tif))
        c.accepted("good DICOM series", pack(good_dcm, False))

        # 1. A corrupt PNG slice: the PNG signature and 100 random bytes.
        bad_png = T("badpng")
        shutil.copytree(good_png, bad_png)
        slice5 = os.path.join(bad_png, "slice_5.png")
        with open(slice5, "wb") as f:
            f.write(b"\x89PNG\r\n\x1a\n" + np.random.default_rng(1).bytes(100))
        c.refused("1 corrupt PNG slice: image-packing", pack(bad_png), [slice5], [])
        if cases:
            # cases/fixed_bed3d.toml with its bed from [packing] instead of particles.file
            case = T("bed.toml")
            with open(os.path.join(cases, "fixed_bed3d.toml")) as f:
                text = f.read()
            with open(case, "w") as f:
                f.write("".join(line for line in text.splitlines(True)
                                if not line.startswith("file =")))
            sets = ["--set", "packing.source=image", "packing.image=" + bad_png,
                    "packing.pixel_size=2.5e-4"]
            out = ["--out", T("run")]
            c.refused("1 corrupt PNG slice: check", [lbdem, "check", case] + sets, [slice5], [])
            c.refused("1 corrupt PNG slice: run", [lbdem, "run", case] + out + sets, [slice5],
                      [])
            if mpiexec:
                c.refused("1 corrupt PNG slice: mpirun -np 2 run",
                          [mpiexec, "-np", "2", "--oversubscribe", lbdem, "run", case] + out + sets,
                          [slice5], [], mpi=True)

            # 8. check identifies the bed as run does: at 0.4 mm voxels the good PNG stack is
            # 16 x 14.4 x 12 mm, its spheres' centres out to 11.2 mm along x in a box 8 mm
            # wide. run refuses the bed before stepping; check must refuse it alike.
            sets8 = ["--set", "packing.source=image", "packing.image=" + good_png,
                     "packing.pixel_size=4e-4"]
            r_run = run([lbdem, "run", case, "--out", T("run8")] + sets8)
            r_check = run([lbdem, "check", case] + sets8)

            def reason(r):
                lines = r.stderr.splitlines()
                return lines[-1].split(": particle ", 1)[-1] if lines else ""
            ok = (r_run.returncode == 2 and r_check.returncode == 2
                  and "outside the domain" in reason(r_run)
                  and reason(r_check) == reason(r_run)
                  and len(r_check.stderr.splitlines()) == 1)
            c.record("8 check refuses the image bed run refuses", ok,
                     "run: exit %d %r; check: exit %d %r" % (r_run.returncode, r_run.stderr[-600:],
                                                           r_check.returncode,
                                                           r_check.stderr[-600:]))
            if ok:
                print("    " + r_check.stderr.strip())

        # 2. Truncated NIfTI: half the voxels; and a header declaring 1000 x 1000 x 190.
        voxels = NX * NY * NZ
        cut = T("cut.nii")
        shutil.copy(good_nii, cut)
        truncate(cut, 352 + voxels // 2)
        c.refused("2 truncated .nii", pack(cut, False), [cut],
                  ["truncated", "%d bytes of voxels" % voxels, "holds %d" % (voxels // 2)])
        cutgz = gz_truncated(good_nii, T("cut.nii.gz"), 0.5)
        c.refused("2 truncated .nii.gz", pack(cutgz, False), [cutgz], ["truncated"])
        cutgz2 = T("cut2.nii.gz")
        shutil.copy(good_niigz, cutgz2)
        truncate(cutgz2, os.path.getsize(good_niigz) // 2)
        c.refused("2 .nii.gz file cut short", pack(cutgz2, False), [cutgz2], ["truncated"])
        huge = T("huge.nii")
        with open(huge, "wb") as f:
            f.write(nifti_header((1000, 1000, 190)))
        c.refused("2 352-byte header of 1000x1000x190 (1 GiB)", pack(huge, False), [huge],
                  ["truncated", "190000000 bytes of voxels", "holds 0"], memory_limit=True)

        # 3. Voxel sizes that are no voxel size.
        for label, value in [("0", 0.0), ("nan", float("nan")), ("inf", float("inf")),
                             ("1e+30", 1e30), ("1e-30", 1e-30)]:
            p = T("spacing_%s.nii" % label)
            with open(p, "wb") as f:
                f.write(nifti_header((NX, NY, NZ), pixdim=(VOXEL_MM, value, VOXEL_MM)))
                f.write(np.ascontiguousarray(data.transpose(2, 1, 0)).tobytes(order="F"))
            c.refused("3 NIfTI pixdim %s" % label, pack(p, False), [p],
                      [label, "packing.pixel_size", "--pixel-size"])
            c.accepted("3 NIfTI pixdim %s, --pixel-size given" % label, pack(p, True))
        zero_dcm, _ = write_dicom(T("dicom_zero"), data, spacing="zero")
        c.refused("3 DICOM PixelSpacing 0\\0", pack(zero_dcm, False), [zero_dcm],
                  ["0", "packing.pixel_size"])
        c.accepted("3 DICOM PixelSpacing 0\\0, --pixel-size given", pack(zero_dcm, True))

        # 4. NaN / inf voxels in a float NIfTI.
        for label, value in [("nan", np.nan), ("inf", np.inf)]:
            f32 = (data / 255.0).astype(np.float32)
            f32[NZ // 2, NY // 2, 3] = value
            p = write_nifti(T("float_%s.nii" % label), f32)
            c.refused("4 float NIfTI with %s" % label, pack(p, False), [p], [label])

        # 5. DICOM series damaged in one slice, or all slices at one position.
        folder, names = write_dicom(T("dicom_nopix"), data, damage=(7, "nopixels"))
        c.refused("5 DICOM slice without pixel data", pack(folder, False), [names[7]], [])
        folder, names = write_dicom(T("dicom_trunc"), data, damage=(11, "truncated"))
        c.refused("5 DICOM truncated slice", pack(folder, False), [names[11]], ["truncated"])
        folder, names = write_dicom(T("dicom_onepos"), data, positions="same")
        c.refused("5 DICOM all slices at one position", pack(folder, False), [folder],
                  ["position"])

        # 6. A truncated multi-page TIFF.
        cut_tif = T("cut.tif")
        shutil.copy(good_tif, cut_tif)
        truncate(cut_tif, os.path.getsize(good_tif) // 2)
        c.refused("6 truncated multi-page TIFF", pack(cut_tif), [cut_tif], ["truncated"])

        # 7. The real reason.
        p = T("header_only.nii")
        with open(p, "wb") as f:
            f.write(nifti_header((NX, NY, NZ)))
        c.refused("7 header-only NIfTI", pack(p, False), [p], ["truncated", "holds 0"])
        p = T("offset_past_end.nii")
        with open(p, "wb") as f:
            f.write(nifti_header((NX, NY, NZ), vox_offset=1e6))
            f.write(np.ascontiguousarray(data.transpose(2, 1, 0)).tobytes(order="F"))
        c.refused("7 NIfTI vox_offset past the end", pack(p, False), [p], ["truncated"])
        p = T("negative_dim.nii")
        with open(p, "wb") as f:
            f.write(nifti_header((NX, -NY, NZ)))
            f.write(np.ascontiguousarray(data.transpose(2, 1, 0)).tobytes(order="F"))
        c.refused("7 NIfTI negative dimension", pack(p, False), [p], ["-%d" % NY])
        import nibabel as nib
        arr = np.ascontiguousarray(data.transpose(2, 1, 0))
        p = T("sform_disagrees.nii")
        image = nib.Nifti1Image(arr, np.diag([0.5, 0.5, 0.5, 1.0]))
        image.header.set_qform(None, code=0)
        image.header["pixdim"][1:4] = VOXEL_MM
        nib.save(image, p)
        c.refused("7 NIfTI pixdim and sform disagree", pack(p, False), [p],
                  ["sform", "pixdim", "0.5 x 0.5 x 0.5 mm", "0.25 x 0.25 x 0.25 mm"])
        p = T("sheared.nii")
        shear = np.diag([VOXEL_MM] * 3 + [1.0])
        shear[0, 1] = 0.2
        image = nib.Nifti1Image(arr, shear)
        image.header.set_qform(None, code=0)
        nib.save(image, p)
        c.refused("7 NIfTI sheared sform: one clean line", pack(p, False), [p],
                  ["orthonormal"])
        folder, names = write_dicom(T("dicom_gap"), data)
        os.remove(names[9])
        c.refused("5 DICOM series missing a slice", pack(folder, False), [folder],
                  ["evenly spaced", os.path.basename(names[8]), os.path.basename(names[10])])
        missing = T("no_such_stack")
        c.refused("7 missing path", pack(missing, False), [missing], ["no such file or folder"])
        cut_png_tif = T("cut_slices")
        os.mkdir(cut_png_tif)
        import tifffile
        for k in range(NZ):
            tifffile.imwrite(os.path.join(cut_png_tif, "s%02d.tif" % k), data[k])
        bad_slice = os.path.join(cut_png_tif, "s04.tif")
        truncate(bad_slice, os.path.getsize(bad_slice) // 2)
        c.refused("7 truncated TIFF slice", pack(cut_png_tif), [bad_slice], ["truncated"])
        # ... and a single-page TIFF cut short, read as a 2D section ("uniform" before).
        section = T("section.tif")
        shutil.copy(os.path.join(cut_png_tif, "s10.tif"), section)
        truncate(section, os.path.getsize(section) // 2)
        c.refused("7 truncated 2D TIFF section", pack(section), [section], ["truncated"])

    if c.failures:
        print("FAILED: %d checks: %s" % (len(c.failures), ", ".join(c.failures)))
        return 1
    print("damaged_stacks: all passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
