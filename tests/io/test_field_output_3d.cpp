// Tests of the 3D output: VtkSeries and Hdf5Fields on a 3D grid, read back with VTK's XML
// readers, the HDF5 C API and h5py, and 3D checkpoints restarted on another number of ranks.
// Registered on 1, 2 and 4 ranks; the blocks are split along z (slabs) and along x, y and z.

#include <gtest/gtest.h>
#include <hdf5.h>
#include <mpi.h>
#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkFieldData.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkStringArray.h>
#include <vtkXMLImageDataReader.h>
#include <vtkXMLPImageDataReader.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "checkpoint.h"
#include "field_output.h"
#include "scratch_dir.h"

namespace {

namespace fs = std::filesystem;
using lbdem::io::CellField;
using lbdem::io::CheckpointContents;
using lbdem::io::CheckpointReader;
using lbdem::io::GridGeometry;
using lbdem::lbm::Box;

constexpr int kNx = 6, kNy = 5, kNz = 8;
constexpr double kDx = 1.5e-3;
const GridGeometry kGrid{kNx, kNy, kDx, kNz};

int rankOf(MPI_Comm comm) {
  int r = 0;
  MPI_Comm_rank(comm, &r);
  return r;
}

int sizeOf(MPI_Comm comm) {
  int s = 1;
  MPI_Comm_size(comm, &s);
  return s;
}

// Start of part k of n nodes split into p parts as evenly as possible.
int splitStart(int n, int p, int k) { return int(long(n) * k / p); }

// Block of `rank` among px * py * pz ranks (x fastest, then y, then z).
Box gridBlock(int rank, int px, int py, int pz) {
  const int i = rank % px, j = (rank / px) % py, k = rank / (px * py);
  Box b;
  b.x0 = splitStart(kNx, px, i);
  b.nx = splitStart(kNx, px, i + 1) - b.x0;
  b.y0 = splitStart(kNy, py, j);
  b.ny = splitStart(kNy, py, j + 1) - b.y0;
  b.z0 = splitStart(kNz, pz, k);
  b.nz = splitStart(kNz, pz, k + 1) - b.z0;
  return b;
}

// Slabs along z only.
Box zSlab(int rank, int size) { return gridBlock(rank, 1, 1, size); }

// A split along several axes: 4 ranks 2 x 1 x 2, 2 ranks 1 x 2 x 1, otherwise along x.
Box mixedBlock(int rank, int size) {
  if (size == 4) return gridBlock(rank, 2, 1, 2);
  if (size == 2) return gridBlock(rank, 1, 2, 1);
  return gridBlock(rank, size, 1, 1);
}

using BlockFn = Box (*)(int, int);

// The value written at global node (x, y, z), component c, of field f: x + 100 y + 10000 z
// plus fractions that tell the components and fields apart (all exact in binary).
double pattern(int x, int y, int z, int c, int f) {
  return x + 100.0 * y + 10000.0 * z + 0.25 * c + 0.125 * f;
}

// Local data of one field on a block, data[c + comps * (x + nx * (y + ny * z))].
std::vector<double> fieldData(const Box& b, int comps, int f) {
  std::vector<double> d(std::size_t(b.cells()) * comps);
  for (int z = 0; z < b.nz; ++z)
    for (int y = 0; y < b.ny; ++y)
      for (int x = 0; x < b.nx; ++x)
        for (int c = 0; c < comps; ++c)
          d[c + comps * (x + b.nx * (y + std::size_t(b.ny) * z))] =
              pattern(b.x0 + x, b.y0 + y, b.z0 + z, c, f);
  return d;
}

struct Fields {
  std::vector<double> density, velocity;
  std::vector<CellField> list;
};

// Scalar "density" (field 0) and vector "velocity" (field 1) of a block.
Fields makeFields(const Box& b) {
  Fields f;
  f.density = fieldData(b, 1, 0);
  f.velocity = fieldData(b, 3, 1);
  f.list = {{"density", 1, f.density.data(), "kg/m^3"}, {"velocity", 3, f.velocity.data(), "m/s"}};
  return f;
}

std::string readText(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Checks the extent, spacing, arrays and every value of a whole-domain 3D image.
void checkImage(vtkImageData* image) {
  ASSERT_NE(image, nullptr);
  int ext[6];
  image->GetExtent(ext);
  const int expected[6] = {0, kNx, 0, kNy, 0, kNz};
  for (int k = 0; k < 6; ++k) EXPECT_EQ(ext[k], expected[k]) << "extent " << k;
  ASSERT_EQ(image->GetNumberOfCells(), vtkIdType(kNx) * kNy * kNz);
  double spacing[3], origin[3];
  image->GetSpacing(spacing);
  image->GetOrigin(origin);
  for (int k = 0; k < 3; ++k) {
    EXPECT_DOUBLE_EQ(spacing[k], kDx);
    EXPECT_DOUBLE_EQ(origin[k], 0.0);
  }
  EXPECT_EQ(image->GetPointData()->GetNumberOfArrays(), 0);

  const char* names[2] = {"density", "velocity"};
  const int comps[2] = {1, 3};
  const char* units[2] = {"kg/m^3", "m/s"};
  for (int f = 0; f < 2; ++f) {
    vtkDataArray* a = image->GetCellData()->GetArray(names[f]);
    ASSERT_NE(a, nullptr) << names[f];
    EXPECT_EQ(a->GetDataType(), VTK_DOUBLE);
    ASSERT_EQ(a->GetNumberOfComponents(), comps[f]);
    ASSERT_EQ(a->GetNumberOfTuples(), vtkIdType(kNx) * kNy * kNz);
    // Known nodes: the cell of the point (x, y, z) found by VTK itself.
    const int nodes[3][3] = {{0, 0, 0}, {kNx - 1, 2, kNz - 1}, {3, kNy - 1, 5}};
    for (const auto& n : nodes) {
      int ijk[3] = {n[0], n[1], n[2]};
      const vtkIdType id = image->ComputeCellId(ijk);
      for (int c = 0; c < comps[f]; ++c)
        EXPECT_EQ(a->GetComponent(id, c), pattern(n[0], n[1], n[2], c, f))
            << names[f] << " at " << n[0] << " " << n[1] << " " << n[2];
    }
    int mismatches = 0;
    for (int z = 0; z < kNz; ++z)
      for (int y = 0; y < kNy; ++y)
        for (int x = 0; x < kNx; ++x)
          for (int c = 0; c < comps[f]; ++c)
            if (a->GetComponent(x + vtkIdType(kNx) * (y + vtkIdType(kNy) * z), c) !=
                pattern(x, y, z, c, f))
              ++mismatches;
    EXPECT_EQ(mismatches, 0) << names[f];

    auto* u = vtkStringArray::SafeDownCast(
        image->GetFieldData()->GetAbstractArray((std::string(names[f]) + "_units").c_str()));
    ASSERT_NE(u, nullptr) << names[f];
    ASSERT_EQ(u->GetNumberOfValues(), 1);
    EXPECT_EQ(u->GetValue(0), units[f]);
  }
}

// Writes one step of a 3D series with the given blocks and reads it back on rank 0.
void writeAndReadSeries(BlockFn blockOf) {
  const int rank = rankOf(MPI_COMM_WORLD), size = sizeOf(MPI_COMM_WORLD);
  const Box box = blockOf(rank, size);
  ScratchDir scratch("field_output_3d");
  const fs::path dir = scratch.path / "vtk";
  lbdem::io::VtkSeries series(MPI_COMM_WORLD, dir, "flow", kGrid, box);
  const Fields f = makeFields(box);
  series.write(7, 0.25, f.list);
  if (rank != 0) return;

  const bool parallel = size > 1;
  const std::string file = std::string("flow_00000007") + (parallel ? ".pvti" : ".vti");
  ASSERT_TRUE(fs::exists(dir / file)) << file;
  EXPECT_NE(readText(series.pvdPath()).find("file=\"" + file + "\""), std::string::npos);
  if (!parallel) {
    vtkNew<vtkXMLImageDataReader> reader;
    reader->SetFileName((dir / file).c_str());
    reader->Update();
    ASSERT_EQ(reader->GetErrorCode(), 0);
    checkImage(reader->GetOutput());
    return;
  }
  vtkNew<vtkXMLPImageDataReader> reader;
  reader->SetFileName((dir / file).c_str());
  reader->Update();
  ASSERT_EQ(reader->GetErrorCode(), 0);
  ASSERT_EQ(reader->GetNumberOfPieces(), size);
  checkImage(reader->GetOutput());

  // Each piece alone holds exactly its rank's block, z included.
  for (int r = 0; r < size; ++r) {
    const fs::path piece = dir / "flow_00000007" / ("piece_" + std::to_string(r) + ".vti");
    vtkNew<vtkXMLImageDataReader> pr;
    pr->SetFileName(piece.c_str());
    pr->Update();
    ASSERT_EQ(pr->GetErrorCode(), 0) << piece;
    int ext[6];
    pr->GetOutput()->GetExtent(ext);
    const Box b = blockOf(r, size);
    const int expected[6] = {b.x0, b.x0 + b.nx, b.y0, b.y0 + b.ny, b.z0, b.z0 + b.nz};
    for (int k = 0; k < 6; ++k) EXPECT_EQ(ext[k], expected[k]) << piece << " extent " << k;
    EXPECT_EQ(pr->GetOutput()->GetNumberOfCells(), b.cells());
  }
}

TEST(VtkSeries3D, SlabsAlongZReadBackByVtk) { writeAndReadSeries(zSlab); }

TEST(VtkSeries3D, BlocksSplitAlongSeveralAxesReadBackByVtk) { writeAndReadSeries(mixedBlock); }

// Reads a numeric scalar attribute converted to int.
int readIntAttribute(hid_t object, const char* name) {
  int value = -1;
  const hid_t attr = H5Aopen(object, name, H5P_DEFAULT);
  EXPECT_GE(attr, 0) << name;
  if (attr < 0) return value;
  EXPECT_GE(H5Aread(attr, H5T_NATIVE_INT, &value), 0) << name;
  H5Aclose(attr);
  return value;
}

// Checks the shapes [nz][ny][nx] and [nz][ny][nx][3], the attributes and every value.
void checkHdf5File(const fs::path& file) {
  const hid_t fid = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(fid, 0);
  EXPECT_EQ(readIntAttribute(fid, "nx"), kNx);
  EXPECT_EQ(readIntAttribute(fid, "ny"), kNy);
  EXPECT_EQ(readIntAttribute(fid, "nz"), kNz);
  const char* names[2] = {"density", "velocity"};
  const int comps[2] = {1, 3};
  for (int f = 0; f < 2; ++f) {
    const hid_t dset = H5Dopen2(fid, names[f], H5P_DEFAULT);
    EXPECT_GE(dset, 0) << names[f];
    if (dset < 0) continue;
    const hid_t space = H5Dget_space(dset);
    hsize_t dims[4] = {0, 0, 0, 0};
    const int ndims = H5Sget_simple_extent_ndims(space);
    H5Sget_simple_extent_dims(space, dims, nullptr);
    H5Sclose(space);
    EXPECT_EQ(ndims, comps[f] == 1 ? 3 : 4) << names[f];
    EXPECT_EQ(dims[0], hsize_t(kNz));
    EXPECT_EQ(dims[1], hsize_t(kNy));
    EXPECT_EQ(dims[2], hsize_t(kNx));
    if (comps[f] > 1) {
      EXPECT_EQ(dims[3], hsize_t(comps[f]));
    }

    std::vector<double> data(std::size_t(kNx) * kNy * kNz * comps[f], -1.0);
    EXPECT_GE(H5Dread(dset, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()), 0);
    int mismatches = 0;
    for (int z = 0; z < kNz; ++z)
      for (int y = 0; y < kNy; ++y)
        for (int x = 0; x < kNx; ++x)
          for (int c = 0; c < comps[f]; ++c)
            if (data[c + comps[f] * (x + kNx * (y + std::size_t(kNy) * z))] !=
                pattern(x, y, z, c, f))
              ++mismatches;
    EXPECT_EQ(mismatches, 0) << names[f];
    H5Dclose(dset);
  }
  H5Fclose(fid);
}

// Writes one 3D HDF5 snapshot with the given blocks and checks it on rank 0 (C API, then h5py).
void writeAndReadHdf5(BlockFn blockOf) {
  const int rank = rankOf(MPI_COMM_WORLD), size = sizeOf(MPI_COMM_WORLD);
  const Box box = blockOf(rank, size);
  ScratchDir scratch("field_output_3d");
  lbdem::io::Hdf5Fields out(MPI_COMM_WORLD, scratch.path, "fields", kGrid, box);
  const Fields f = makeFields(box);
  const fs::path written = out.write(3, 0.5, f.list);
  if (rank != 0) return;
  checkHdf5File(written);

  // The same file as analysis scripts see it (exit status 77: no h5py on this machine).
  const std::string command = std::string("/usr/bin/python3 ") + LBDEM_IO_H5PY_CHECK + " " +
                              written.string() + " > /dev/null 2>&1";
  const int status = std::system(command.c_str());
  ASSERT_NE(status, -1);
  if (WIFEXITED(status) && WEXITSTATUS(status) == 77) GTEST_SKIP() << "no h5py";
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0)
      << "h5py check failed: " << command << " (status " << status << ")";
}

TEST(Hdf5Fields3D, SlabsAlongZGiveGlobalDatasets) { writeAndReadHdf5(zSlab); }

TEST(Hdf5Fields3D, BlocksSplitAlongSeveralAxesGiveGlobalDatasets) { writeAndReadHdf5(mixedBlock); }

TEST(FieldOutput3D, RejectsBlockOutsideTheLatticeAlongZ) {
  Box beyond = zSlab(0, 1);
  beyond.z0 = 2;  // z0 + nz > kNz
  EXPECT_THROW(lbdem::io::VtkSeries(MPI_COMM_WORLD, "unused", "x", kGrid, beyond),
               std::invalid_argument);
  Box flat = zSlab(0, 1);
  flat.nz = 0;
  EXPECT_THROW(lbdem::io::Hdf5Fields(MPI_COMM_WORLD, "unused", "x", kGrid, flat),
               std::invalid_argument);
}

// The checkpoint arrays: 19 populations per node, with values whose every bit matters, and a
// scalar per node.
constexpr int kQ = 19;

double population(int x, int y, int z, int i) {
  const long n = i + kQ * (x + kNx * (y + long(kNy) * z));
  return (1.0 / 3.0) * (1.0 + 1e-3 * std::sin(0.37 * double(n) + 0.1));
}

std::vector<double> populations(const Box& b) {
  std::vector<double> d(std::size_t(b.cells()) * kQ);
  for (int z = 0; z < b.nz; ++z)
    for (int y = 0; y < b.ny; ++y)
      for (int x = 0; x < b.nx; ++x)
        for (int i = 0; i < kQ; ++i)
          d[i + kQ * (x + b.nx * (y + std::size_t(b.ny) * z))] =
              population(b.x0 + x, b.y0 + y, b.z0 + z, i);
  return d;
}

// Number of values of a read-back block whose bits differ from what was written.
int bitMismatches(const std::vector<double>& got, const std::vector<double>& want) {
  if (got.size() != want.size()) return int(want.size()) + 1;
  int n = 0;
  for (std::size_t k = 0; k < got.size(); ++k) {
    std::uint64_t a = 0, b = 0;
    std::memcpy(&a, &got[k], sizeof a);
    std::memcpy(&b, &want[k], sizeof b);
    if (a != b) ++n;
  }
  return n;
}

// Reads the checkpoint on `comm` with the blocks of blockOf and checks every bit.
void readBackBitwise(MPI_Comm comm, const fs::path& path, BlockFn blockOf) {
  const Box box = blockOf(rankOf(comm), sizeOf(comm));
  CheckpointReader reader(comm, path, kGrid, box);
  EXPECT_TRUE(reader.hasArray("f"));
  EXPECT_TRUE(reader.hasArray("solid"));
  EXPECT_EQ(bitMismatches(reader.array("f", kQ), populations(box)), 0) << sizeOf(comm) << " ranks";
  EXPECT_EQ(bitMismatches(reader.array("solid", 1), fieldData(box, 1, 2)), 0);
  EXPECT_EQ(reader.number("time"), 0.1);
  EXPECT_EQ(reader.text("case"), "duct");
}

// Written on 2 ranks (z slabs; 1 on a serial run), read back on 1 rank and on every rank
// (4 ranks: 2 x 1 x 2 blocks), bit for bit.
TEST(Checkpoint3D, WrittenOnTwoRanksReadsBackOnOneAndOnFour) {
  const int rank = rankOf(MPI_COMM_WORLD);
  ScratchDir scratch("field_output_3d");
  const fs::path path = scratch.path / "lattice.h5";
  if (rank == 0) fs::create_directories(scratch.path);

  MPI_Comm writers = MPI_COMM_NULL;
  MPI_Comm_split(MPI_COMM_WORLD, rank < 2 ? 0 : MPI_UNDEFINED, rank, &writers);
  if (writers != MPI_COMM_NULL) {
    const Box box = zSlab(rankOf(writers), sizeOf(writers));
    const std::vector<double> f = populations(box), solid = fieldData(box, 1, 2);
    CheckpointContents contents;
    contents.arrays = {{"f", kQ, f.data(), ""}, {"solid", 1, solid.data(), ""}};
    contents.numbers = {{"time", 0.1}};
    contents.texts = {{"case", "duct"}};
    lbdem::io::writeCheckpointFile(writers, path, kGrid, box, contents);
    MPI_Comm_free(&writers);
  }
  MPI_Barrier(MPI_COMM_WORLD);

  if (rank == 0) {
    // The file's own shape: [nz][ny][nx][components], scalars included, and the 3D marker.
    const hid_t fid = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    ASSERT_GE(fid, 0);
    EXPECT_EQ(readIntAttribute(fid, "nz"), kNz);
    EXPECT_EQ(readIntAttribute(fid, "format"), lbdem::io::kCheckpointFormat);
    const hid_t dset = H5Dopen2(fid, "solid", H5P_DEFAULT);
    const hid_t space = H5Dget_space(dset);
    hsize_t dims[4] = {0, 0, 0, 0};
    EXPECT_EQ(H5Sget_simple_extent_ndims(space), 4);
    H5Sget_simple_extent_dims(space, dims, nullptr);
    EXPECT_EQ(dims[0], hsize_t(kNz));
    EXPECT_EQ(dims[1], hsize_t(kNy));
    EXPECT_EQ(dims[2], hsize_t(kNx));
    EXPECT_EQ(dims[3], 1u);
    H5Sclose(space);
    H5Dclose(dset);
    H5Fclose(fid);

    readBackBitwise(MPI_COMM_SELF, path, zSlab);
  }
  readBackBitwise(MPI_COMM_WORLD, path, mixedBlock);
}

// The message of the runtime_error a reader throws on every rank ("" when none).
std::string readerError(const fs::path& path, const GridGeometry& grid, const Box& box) {
  try {
    CheckpointReader reader(MPI_COMM_WORLD, path, grid, box);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return {};
}

TEST(Checkpoint3D, RefusesTheOtherDimensionAndAnotherDepth) {
  const int rank = rankOf(MPI_COMM_WORLD), size = sizeOf(MPI_COMM_WORLD);
  ScratchDir scratch("field_output_3d");
  if (rank == 0) fs::create_directories(scratch.path);
  MPI_Barrier(MPI_COMM_WORLD);

  // A 2D checkpoint (rows split) of the same nx x ny.
  const GridGeometry grid2d{kNx, kNy, kDx};
  Box rows = gridBlock(rank, 1, size, 1);
  rows.z0 = 0;
  rows.nz = 1;
  const std::vector<double> f2d = fieldData(rows, 9, 0);
  CheckpointContents contents2d;
  contents2d.arrays = {{"f", 9, f2d.data(), ""}};
  const fs::path file2d = scratch.path / "lattice2d.h5";
  lbdem::io::writeCheckpointFile(MPI_COMM_WORLD, file2d, grid2d, rows, contents2d);

  // A 3D checkpoint.
  const Box slab = zSlab(rank, size);
  const std::vector<double> f3d = populations(slab);
  CheckpointContents contents3d;
  contents3d.arrays = {{"f", kQ, f3d.data(), ""}};
  const fs::path file3d = scratch.path / "lattice3d.h5";
  lbdem::io::writeCheckpointFile(MPI_COMM_WORLD, file3d, kGrid, slab, contents3d);

  // The 2D file keeps the 2D layout: no "nz", [ny][nx][9]; it still reads in 2D.
  if (rank == 0) {
    const hid_t fid = H5Fopen(file2d.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    ASSERT_GE(fid, 0);
    EXPECT_EQ(H5Aexists(fid, "nz"), 0);
    const hid_t dset = H5Dopen2(fid, "f", H5P_DEFAULT);
    const hid_t space = H5Dget_space(dset);
    EXPECT_EQ(H5Sget_simple_extent_ndims(space), 3);
    H5Sclose(space);
    H5Dclose(dset);
    H5Fclose(fid);
  }
  {
    CheckpointReader reader(MPI_COMM_WORLD, file2d, grid2d, rows);
    EXPECT_EQ(bitMismatches(reader.array("f", 9), f2d), 0);
  }

  const std::string refuse2d = readerError(file2d, kGrid, slab);
  EXPECT_NE(refuse2d.find(file2d.string()), std::string::npos) << refuse2d;
  EXPECT_NE(refuse2d.find("a 2D checkpoint (6 x 5), the case is 3D (6 x 5 x 8)"), std::string::npos)
      << refuse2d;

  const std::string refuse3d = readerError(file3d, grid2d, rows);
  EXPECT_NE(refuse3d.find(file3d.string()), std::string::npos) << refuse3d;
  EXPECT_NE(refuse3d.find("a 3D checkpoint (6 x 5 x 8), the case is 2D (6 x 5)"), std::string::npos)
      << refuse3d;

  const GridGeometry shallower{kNx, kNy, kDx, kNz / 2};
  const std::string depth = readerError(file3d, shallower, gridBlock(rank, 1, 1, 1));
  EXPECT_NE(depth.find(file3d.string()), std::string::npos) << depth;
  EXPECT_NE(depth.find("a checkpoint of a 6 x 5 x 8 lattice, the case has 6 x 5 x 4"),
            std::string::npos)
      << depth;
}

}  // namespace
