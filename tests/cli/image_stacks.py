#!/usr/bin/python3
"""image_stacks.py LBDEM: `lbdem image-packing` on 3D stacks written by other programs.

A known packing of spheres (random sequential addition, a fixed seed, some spheres in exact
contact, the others at least 1.5 voxels apart) is rendered as a blurred, noisy 8-bit volume and
written four ways, none of them by lbdem: a NIfTI file (nibabel), a DICOM series of one file per
slice under shuffled names (pydicom), a multi-page TIFF (tifffile) and a folder of PNG slices
slice_1.png ... slice_N.png (PIL). For each, `lbdem image-packing` must find the same spheres:
one to one, every centre and radius within a quarter of a voxel (the bound of
tests/coupling/bed/test_stack_packing.cpp for the same blur and noise). NIfTI and DICOM are read without
--pixel-size, so the spacing must come from the header. A PNG folder without --pixel-size must be
refused with exit status 2 and one line naming pixel_size.

Exit status 0 when all pass, 1 otherwise.
"""
import csv
import io
import os
import subprocess
import sys
import tempfile
import time

import numpy as np
from scipy import ndimage

NX, NY, NZ = 64, 56, 48          # the box in voxels along x (columns), y (rows), z (slices)
VOXEL = 3e-4                     # voxel size [m] (0.3 mm)
R_MIN, R_MAX = 5.0, 8.0          # sphere radii [voxels]
N_SPHERES = 24
MIN_GAP = 1.5                    # gap between spheres not in contact [voxels]
MARGIN = 1.0                     # room between a sphere and the box's faces [voxels]
BOUND = 0.25                     # on centres and radii [voxels]: the blur moves a sphere's
                                 # half-level surface by about sigma^2 / R <= 0.2 voxel
SEED = 20240611


# --- The known packing -------------------------------------------------------------------------

def fits(centre, r, spheres, contact=None):
    """Whether a sphere (centre, r) lies inside the box with MARGIN to spare and clear of the
    spheres, by at least MIN_GAP but for the one numbered `contact`, which it touches."""
    upper = np.array([NX, NY, NZ], float)
    if np.any(centre - r < MARGIN) or np.any(centre + r > upper - MARGIN):
        return False
    for n, (c, rc) in enumerate(spheres):
        if n != contact and np.linalg.norm(centre - c) < r + rc + MIN_GAP:
            return False
    return True


def packing(rng):
    """N_SPHERES spheres as [(centre, r)] in voxel units (voxel i spans [i, i + 1] along x), placed
    one by one; about every third one in exact contact with an earlier sphere. Returns the
    spheres and the number of contacts."""
    spheres, contacts = [], 0
    upper = np.array([NX, NY, NZ], float)
    while len(spheres) < N_SPHERES:
        r = rng.uniform(R_MIN, R_MAX)
        if spheres and len(spheres) % 3 == 1:
            # in contact with an earlier sphere, at a random direction from it
            for _ in range(200):
                n = int(rng.integers(len(spheres)))
                u = rng.normal(size=3)
                u /= np.linalg.norm(u)
                centre = spheres[n][0] + (spheres[n][1] + r) * u
                if fits(centre, r, spheres, contact=n):
                    spheres.append((centre, r))
                    contacts += 1
                    break
            else:
                continue
        else:
            centre = rng.uniform(r + MARGIN, upper - r - MARGIN)
            if fits(centre, r, spheres):
                spheres.append((centre, r))
    return spheres, contacts


# --- Rendering ---------------------------------------------------------------------------------

def render(spheres, rng):
    """The 8-bit volume, indexed [k, j, i] (slice, row, column): each voxel's fraction inside the
    spheres (4 x 4 x 4 points per voxel near the surfaces), blurred (sigma 1 voxel), with noise of
    5 % of the range, clipped to [0, 1], as round(255 g)."""
    fraction = np.zeros((NZ, NY, NX))
    offsets = (np.arange(4) + 0.5) / 4.0                 # sub-points within a voxel
    sub = np.stack(np.meshgrid(offsets, offsets, offsets, indexing="ij"), -1).reshape(-1, 3)
    half_diagonal = np.sqrt(3.0) / 2.0
    for centre, r in spheres:
        lo = np.maximum(np.floor(centre - r).astype(int), 0)
        hi = np.minimum(np.ceil(centre + r).astype(int), [NX, NY, NZ])
        i, j, k = np.meshgrid(*(np.arange(lo[a], hi[a]) for a in range(3)), indexing="ij")
        corners = np.stack([i, j, k], -1).astype(float)  # (x, y, z) of each voxel's low corner
        d = np.linalg.norm(corners + 0.5 - centre, axis=-1)
        inside = d <= r - half_diagonal
        near = np.abs(d - r) < half_diagonal
        f = inside.astype(float)
        points = corners[near][:, None, :] + sub[None, :, :]
        f[near] = np.mean(np.linalg.norm(points - centre, axis=-1) <= r, axis=1)
        # the spheres do not overlap: their fractions add
        fraction[k, j, i] += f
    grey = ndimage.gaussian_filter(np.minimum(fraction, 1.0), sigma=1.0, mode="reflect")
    grey += rng.normal(0.0, 0.05, grey.shape)
    return np.round(255.0 * np.clip(grey, 0.0, 1.0)).astype(np.uint8)


# --- The writers -------------------------------------------------------------------------------

def write_nifti(volume, folder):
    """A .nii.gz; NIfTI's first index is x (the columns), its pixdim the voxel size in mm."""
    import nibabel as nib
    mm = VOXEL * 1e3
    image = nib.Nifti1Image(np.ascontiguousarray(volume.transpose(2, 1, 0)),
                            np.diag([mm, mm, mm, 1.0]))
    image.header.set_xyzt_units("mm")
    path = os.path.join(folder, "bed.nii.gz")
    nib.save(image, path)
    return path


def write_dicom(volume, folder, rng):
    """A CT series, one file per slice, under random hex names (so only the positions order it)."""
    import pydicom
    from pydicom.dataset import Dataset, FileDataset, FileMetaDataset
    from pydicom.uid import ExplicitVRLittleEndian, generate_uid
    ct_image_storage = "1.2.840.10008.5.1.4.1.1.2"
    mm = VOXEL * 1e3
    study, series, frame = generate_uid(), generate_uid(), generate_uid()
    stack = os.path.join(folder, "series")
    os.mkdir(stack)
    names = set()
    while len(names) < NZ:
        names.add("%016x" % int(rng.integers(1 << 62)))
    for k, name in zip(range(NZ), rng.permutation(sorted(names))):
        meta = FileMetaDataset()
        meta.MediaStorageSOPClassUID = ct_image_storage
        meta.MediaStorageSOPInstanceUID = generate_uid()
        meta.TransferSyntaxUID = ExplicitVRLittleEndian
        meta.ImplementationClassUID = pydicom.uid.PYDICOM_IMPLEMENTATION_UID
        path = os.path.join(stack, name)
        ds = FileDataset(path, Dataset(), file_meta=meta, preamble=b"\0" * 128)
        ds.is_little_endian, ds.is_implicit_VR = True, False
        ds.SOPClassUID = ct_image_storage
        ds.SOPInstanceUID = meta.MediaStorageSOPInstanceUID
        ds.StudyInstanceUID, ds.SeriesInstanceUID, ds.FrameOfReferenceUID = study, series, frame
        ds.Modality = "CT"
        ds.PatientName, ds.PatientID = "packed^bed", "lbdem-test"
        ds.StudyID, ds.SeriesNumber, ds.InstanceNumber = "1", 1, k + 1
        ds.ImagePositionPatient = [0.0, 0.0, k * mm]
        ds.ImageOrientationPatient = [1, 0, 0, 0, 1, 0]
        ds.PixelSpacing = [mm, mm]
        ds.SliceThickness = mm
        ds.Rows, ds.Columns = NY, NX
        ds.SamplesPerPixel = 1
        ds.PhotometricInterpretation = "MONOCHROME2"
        ds.BitsAllocated, ds.BitsStored, ds.HighBit, ds.PixelRepresentation = 8, 8, 7, 0
        ds.RescaleIntercept, ds.RescaleSlope = 0, 1
        ds.PixelData = np.ascontiguousarray(volume[k]).tobytes()
        ds.save_as(path, write_like_original=False)
    return stack


def write_tiff(volume, folder):
    """One multi-page TIFF, a page per slice."""
    import tifffile
    path = os.path.join(folder, "bed.tif")
    tifffile.imwrite(path, volume, photometric="minisblack")
    return path


def write_png(volume, folder):
    """A folder of slice_1.png ... slice_N.png, no zero padding: only a natural sort orders it."""
    from PIL import Image
    stack = os.path.join(folder, "slices")
    os.mkdir(stack)
    for k in range(NZ):
        Image.fromarray(volume[k], mode="L").save(os.path.join(stack, "slice_%d.png" % (k + 1)))
    return stack


# --- Running lbdem and comparing ---------------------------------------------------------------

def read_particles(path):
    """The particle file's spheres as an (n, 4) array of x, y, z, r [m]."""
    with open(path) as f:
        lines = [line for line in f if line.strip() and not line.startswith("#")]
    rows = list(csv.DictReader(io.StringIO("".join(lines))))
    return np.array([[float(row[key]) for key in ("x", "y", "z", "r")] for row in rows])


def run_and_compare(lbdem, name, stack, folder, spheres, pixel_size):
    """Runs lbdem image-packing on a stack and compares what it found with the spheres. Returns
    a list of failures (empty when it passed) and prints the summary line."""
    out = os.path.join(folder, name + ".csv")
    command = [lbdem, "image-packing", stack, "--out", out]
    if pixel_size:
        command += ["--pixel-size", repr(VOXEL)]
    start = time.monotonic()
    run = subprocess.run(command, capture_output=True, text=True)
    seconds = time.monotonic() - start
    if run.returncode != 0:
        return ["%s: %s exited with %d:\n%s%s" % (name, " ".join(command), run.returncode,
                                                  run.stdout, run.stderr)]
    found = read_particles(out)
    truth = np.array([list(c) + [r] for c, r in spheres])
    problems = []
    if len(found) == 0:
        return ["%s: no spheres in %s" % (name, out)]
    # the radii in metres: the voxel size was known (the header's, where none was passed)
    r_found = found[:, 3]
    if not np.all((r_found > 0.5 * R_MIN * VOXEL) & (r_found < 2.0 * R_MAX * VOXEL)):
        problems.append("%s: radii %.3g to %.3g m, not %.3g to %.3g m: the voxel size was not %g m"
                        % (name, r_found.min(), r_found.max(), R_MIN * VOXEL, R_MAX * VOXEL,
                           VOXEL))
    found_vox = found / VOXEL
    distance = np.linalg.norm(truth[:, None, :3] - found_vox[None, :, :3], axis=-1)
    nearest = np.argmin(distance, axis=1)
    centre_error = distance[np.arange(len(truth)), nearest]
    radius_error = np.abs(found_vox[nearest, 3] - truth[:, 3])
    if len(found) != len(truth):
        problems.append("%s: %d spheres found, %d known" % (name, len(found), len(truth)))
    if len(set(nearest.tolist())) != len(truth):
        problems.append("%s: not one to one: found spheres %s are each nearest to several known"
                        % (name, sorted({n for n in nearest.tolist()
                                         if np.count_nonzero(nearest == n) > 1})))
    for n in np.flatnonzero((centre_error > BOUND) | (radius_error > BOUND)):
        c, r = truth[n, :3], truth[n, 3]
        f = found_vox[nearest[n]]
        problems.append("%s: sphere at (%.2f, %.2f, %.2f) r %.2f voxels: found (%.2f, %.2f, %.2f) "
                        "r %.2f: centre off by %.2f, radius by %.2f voxels (bound %.1f)"
                        % (name, *c, r, *f[:3], f[3], centre_error[n], radius_error[n], BOUND))
    print("%-6s %2d of %2d spheres; centre error mean %.3f max %.3f, radius error mean %.3f "
          "max %.3f voxels; %.1f s: %s"
          % (name, len(found), len(truth), centre_error.mean(), centre_error.max(),
             radius_error.mean(), radius_error.max(), seconds, "ok" if not problems else "FAILED"))
    return problems


def check_pixel_size_refused(lbdem, stack, folder):
    """A PNG folder without --pixel-size: exit status 2, one line on stderr naming pixel_size."""
    command = [lbdem, "image-packing", stack, "--out", os.path.join(folder, "refused.csv")]
    run = subprocess.run(command, capture_output=True, text=True)
    lines = run.stderr.splitlines()
    ok = run.returncode == 2 and len(lines) == 1 and "pixel_size" in lines[0]
    print("refuse PNG without --pixel-size: exit %d, stderr %r: %s"
          % (run.returncode, run.stderr, "ok" if ok else "FAILED"))
    if ok:
        return []
    return ["PNG folder without --pixel-size: expected exit 2 and one line with pixel_size on "
            "stderr, got exit %d and stderr %r" % (run.returncode, run.stderr)]


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: image_stacks.py LBDEM")
    lbdem = sys.argv[1]
    rng = np.random.default_rng(SEED)
    spheres, contacts = packing(rng)
    volume = render(spheres, rng)
    print("%d spheres (%d in contact with an earlier one) in %d x %d x %d voxels of %g m"
          % (len(spheres), contacts, NX, NY, NZ, VOXEL))
    problems = []
    with tempfile.TemporaryDirectory() as folder:
        stacks = [("nifti", write_nifti(volume, folder), False),
                  ("dicom", write_dicom(volume, folder, rng), False),
                  ("tiff", write_tiff(volume, folder), True),
                  ("png", write_png(volume, folder), True)]
        for name, stack, pixel_size in stacks:
            problems += run_and_compare(lbdem, name, stack, folder, spheres, pixel_size)
        problems += check_pixel_size_refused(lbdem, stacks[3][1], folder)
    if problems:
        print("FAILED:\n  " + "\n  ".join(problems))
        return 1
    print("image_stacks: all passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
