// Fields given by CellField::fill (one component at a time, the way a checkpoint writes its
// populations) and arrays read one component at a time (CheckpointReader::arrayComponent):
// the files written with fill are read back with the HDF5 C API and compared, dataset for
// dataset (shape, type, layout, attributes, every bit), with the same fields written from
// interleaved data, in 2D and 3D, for Hdf5Fields and checkpoints. Registered on 1 and 2 ranks
// (rows split in 2D; blocks split along x, y or z in 3D).

#include <gtest/gtest.h>
#include <hdf5.h>
#include <mpi.h>

#include <cstdint>
#include <cstring>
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

const GridGeometry kGrid2d{13, 7, 2.5e-3};
const GridGeometry kGrid3d{6, 5, 2.0e-3, 8};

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

int splitStart(int n, int p, int k) { return int(long(n) * k / p); }

// This rank's block: 2D rows split among the ranks; 3D split along `axis` (0 x, 1 y, 2 z).
Box blockOf(const GridGeometry& g, int rank, int size, int axis = 2) {
  Box b;
  b.nx = g.nx;
  b.ny = g.ny;
  b.nz = g.nz;
  if (!g.is3d() || axis == 1) {
    b.y0 = splitStart(g.ny, size, rank);
    b.ny = splitStart(g.ny, size, rank + 1) - b.y0;
  } else if (axis == 0) {
    b.x0 = splitStart(g.nx, size, rank);
    b.nx = splitStart(g.nx, size, rank + 1) - b.x0;
  } else {
    b.z0 = splitStart(g.nz, size, rank);
    b.nz = splitStart(g.nz, size, rank + 1) - b.z0;
  }
  return b;
}

// A value of global node n, component c, field f in [1, 2) whose every mantissa bit matters:
// made of the bits of a hash, with no arithmetic that the compiler could round two ways.
double value(long n, int c, int f) {
  std::uint64_t h = std::uint64_t(n) * 0x9E3779B97F4A7C15ull ^ std::uint64_t(c + 64 * f) << 40;
  h ^= h >> 29;
  h *= 0xBF58476D1CE4E5B9ull;
  h ^= h >> 32;
  const std::uint64_t bits = 0x3FF0000000000000ull | (h & 0x000FFFFFFFFFFFFFull);
  double v = 0.0;
  std::memcpy(&v, &bits, sizeof v);
  return v;
}

long globalNode(const GridGeometry& g, const Box& b, int x, int y, int z) {
  return (b.x0 + x) + long(g.nx) * ((b.y0 + y) + long(g.ny) * (b.z0 + z));
}

// Interleaved data of a block, data[c + comps * (x + nx (y + ny z))].
std::vector<double> interleaved(const GridGeometry& g, const Box& b, int comps, int f) {
  std::vector<double> d(std::size_t(b.cells()) * comps);
  std::size_t k = 0;
  for (int z = 0; z < b.nz; ++z)
    for (int y = 0; y < b.ny; ++y)
      for (int x = 0; x < b.nx; ++x)
        for (int c = 0; c < comps; ++c) d[k++] = value(globalNode(g, b, x, y, z), c, f);
  return d;
}

// One component of a block, values[x + nx (y + ny z)], as fill gives it.
void component(const GridGeometry& g, const Box& b, int c, int f, double* values) {
  std::size_t k = 0;
  for (int z = 0; z < b.nz; ++z)
    for (int y = 0; y < b.ny; ++y)
      for (int x = 0; x < b.nx; ++x) values[k++] = value(globalNode(g, b, x, y, z), c, f);
}

// Fields of the given component counts, from data (fill null) or from fill (data null).
struct Fields {
  std::vector<std::vector<double>> data;
  std::vector<CellField> list;
};

Fields makeFields(const GridGeometry& g, const Box& b, const std::vector<int>& comps,
                  bool withFill) {
  Fields out;
  out.data.resize(comps.size());
  for (std::size_t f = 0; f < comps.size(); ++f) {
    CellField field;
    field.name = "field" + std::to_string(f);
    field.components = comps[f];
    field.units = "unit" + std::to_string(f);
    if (withFill) {
      field.fill = [g, b, f](int c, double* values) { component(g, b, c, int(f), values); };
    } else {
      out.data[f] = interleaved(g, b, comps[f], int(f));
      field.data = out.data[f].data();
    }
    out.list.push_back(field);
  }
  return out;
}

// The names of an object's attributes, by name.
std::vector<std::string> attributeNames(hid_t object) {
  std::vector<std::string> names;
  H5Aiterate2(
      object, H5_INDEX_NAME, H5_ITER_INC, nullptr,
      [](hid_t, const char* name, const H5A_info_t*, void* out) -> herr_t {
        static_cast<std::vector<std::string>*>(out)->push_back(name);
        return 0;
      },
      &names);
  return names;
}

// The raw bytes of an attribute in its file type, and that type's class and size.
std::string attributeBytes(hid_t object, const std::string& name) {
  const hid_t attr = H5Aopen(object, name.c_str(), H5P_DEFAULT);
  if (attr < 0) return "<none>";
  const hid_t type = H5Aget_type(attr);
  const hid_t space = H5Aget_space(attr);
  const std::size_t n = std::size_t(H5Sget_simple_extent_npoints(space)) * H5Tget_size(type);
  std::string bytes(n, '\0');
  H5Aread(attr, type, bytes.data());
  bytes += "|class " + std::to_string(int(H5Tget_class(type))) + " size " +
           std::to_string(H5Tget_size(type));
  H5Sclose(space);
  H5Tclose(type);
  H5Aclose(attr);
  return bytes;
}

// Compares dataset `name` of two files: shape, type, layout, attributes and every bit of the
// values. Returns what differs ("" when identical).
std::string compareDatasets(const fs::path& a, const fs::path& b, const std::string& name) {
  const hid_t fa = H5Fopen(a.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  const hid_t fb = H5Fopen(b.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (fa < 0 || fb < 0) return "cannot open the files";
  std::string diff;
  const hid_t da = H5Dopen2(fa, name.c_str(), H5P_DEFAULT);
  const hid_t db = H5Dopen2(fb, name.c_str(), H5P_DEFAULT);
  if (da < 0 || db < 0) {
    diff = "no dataset " + name;
  } else {
    const hid_t sa = H5Dget_space(da), sb = H5Dget_space(db);
    hsize_t dimsA[8] = {0}, dimsB[8] = {0};
    const int ra = H5Sget_simple_extent_dims(sa, dimsA, nullptr);
    const int rb = H5Sget_simple_extent_dims(sb, dimsB, nullptr);
    if (ra != rb || std::memcmp(dimsA, dimsB, sizeof dimsA) != 0) diff += "shape; ";
    const hid_t ta = H5Dget_type(da), tb = H5Dget_type(db);
    if (H5Tequal(ta, tb) <= 0) diff += "type; ";
    const hid_t pa = H5Dget_create_plist(da), pb = H5Dget_create_plist(db);
    if (H5Pget_layout(pa) != H5Pget_layout(pb)) diff += "layout; ";
    if (attributeNames(da) != attributeNames(db)) diff += "attribute names; ";
    for (const std::string& attr : attributeNames(da)) {
      if (attributeBytes(da, attr) != attributeBytes(db, attr)) diff += "attribute " + attr + "; ";
    }
    // The values as doubles, compared bit for bit.
    const std::size_t n = std::size_t(H5Sget_simple_extent_npoints(sa));
    std::vector<double> xa(n, 1.0), xb(n, 2.0);
    if (H5Dread(da, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, xa.data()) < 0 ||
        H5Dread(db, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, xb.data()) < 0)
      diff += "unreadable; ";
    std::vector<std::uint64_t> va(n), vb(n);
    std::memcpy(va.data(), xa.data(), n * sizeof(double));
    std::memcpy(vb.data(), xb.data(), n * sizeof(double));
    std::size_t mismatches = 0;
    for (std::size_t k = 0; k < n; ++k) mismatches += va[k] != vb[k];
    if (mismatches) diff += std::to_string(mismatches) + " values differ; ";
    H5Pclose(pa);
    H5Pclose(pb);
    H5Tclose(ta);
    H5Tclose(tb);
    H5Sclose(sa);
    H5Sclose(sb);
  }
  if (da >= 0) H5Dclose(da);
  if (db >= 0) H5Dclose(db);
  // The root attributes too: the file is the one data would give.
  if (attributeNames(fa) != attributeNames(fb)) diff += "root attribute names; ";
  H5Fclose(fa);
  H5Fclose(fb);
  return diff;
}

// Every value of a dataset, in its file order, read as doubles.
std::vector<double> readAll(const fs::path& file, const std::string& name) {
  std::vector<double> out;
  const hid_t fid = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (fid < 0) return out;
  const hid_t dset = H5Dopen2(fid, name.c_str(), H5P_DEFAULT);
  if (dset >= 0) {
    const hid_t space = H5Dget_space(dset);
    out.resize(std::size_t(H5Sget_simple_extent_npoints(space)));
    H5Dread(dset, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data());
    H5Sclose(space);
    H5Dclose(dset);
  }
  H5Fclose(fid);
  return out;
}

int bitMismatches(const std::vector<double>& got, const std::vector<double>& want) {
  if (got.size() != want.size()) return int(want.size()) + 1;
  int n = 0;
  for (std::size_t k = 0; k < got.size(); ++k) {
    std::uint64_t a = 0, b = 0;
    std::memcpy(&a, &got[k], sizeof a);
    std::memcpy(&b, &want[k], sizeof b);
    n += a != b;
  }
  return n;
}

// Hdf5Fields: a scalar, a vector and a 9-component field, written from data and from fill.
void hdf5FieldsAgree(const GridGeometry& grid, int axis) {
  const int rank = rankOf(MPI_COMM_WORLD), size = sizeOf(MPI_COMM_WORLD);
  const Box box = blockOf(grid, rank, size, axis);
  ScratchDir scratch("field_fill");
  const std::vector<int> comps = {1, 3, 9};
  const Fields data = makeFields(grid, box, comps, false);
  const Fields fill = makeFields(grid, box, comps, true);
  lbdem::io::Hdf5Fields outData(MPI_COMM_WORLD, scratch.path / "data", "f", grid, box);
  lbdem::io::Hdf5Fields outFill(MPI_COMM_WORLD, scratch.path / "fill", "f", grid, box);
  const fs::path a = outData.write(5, 0.25, data.list, {{"tau", 0.8}});
  const fs::path b = outFill.write(5, 0.25, fill.list, {{"tau", 0.8}});
  if (rank != 0) return;
  for (std::size_t f = 0; f < comps.size(); ++f) {
    const std::string name = "field" + std::to_string(f);
    EXPECT_EQ(compareDatasets(a, b, name), "") << name << ", " << size << " ranks, split " << axis;
    // And the values are those of the whole domain (not two equally wrong files).
    const Box all = blockOf(grid, 0, 1);
    EXPECT_EQ(bitMismatches(readAll(b, name), interleaved(grid, all, comps[f], int(f))), 0) << name;
  }
}

TEST(FieldFill, Hdf5FieldsWithFillAreThoseWithData2D) { hdf5FieldsAgree(kGrid2d, 1); }

TEST(FieldFill, Hdf5FieldsWithFillAreThoseWithData3D) {
  for (int axis = 0; axis < 3; ++axis) hdf5FieldsAgree(kGrid3d, axis);
}

// A checkpoint with populations (Q values per node) and a scalar (written with its component
// axis), from data and from fill; then read back whole and a component at a time.
void checkpointsAgree(const GridGeometry& grid, int q) {
  const int rank = rankOf(MPI_COMM_WORLD), size = sizeOf(MPI_COMM_WORLD);
  const Box box = blockOf(grid, rank, size);
  ScratchDir scratch("field_fill");
  const std::vector<int> comps = {q, 1};
  const Fields data = makeFields(grid, box, comps, false);
  const Fields fill = makeFields(grid, box, comps, true);
  const fs::path a = scratch.path / "data.h5", b = scratch.path / "fill.h5";
  CheckpointContents contents;
  contents.numbers = {{"step", 12.0}};
  contents.texts = {{"case", "fill"}};
  contents.arrays = data.list;
  lbdem::io::writeCheckpointFile(MPI_COMM_WORLD, a, grid, box, contents);
  contents.arrays = fill.list;
  lbdem::io::writeCheckpointFile(MPI_COMM_WORLD, b, grid, box, contents);
  if (rank == 0) {
    EXPECT_EQ(compareDatasets(a, b, "field0"), "") << size << " ranks";
    EXPECT_EQ(compareDatasets(a, b, "field1"), "") << size << " ranks";
  }

  // arrayComponent gives exactly the components of array(), on this rank's block and (rank 0
  // alone) on the whole domain.
  auto componentsOfArray = [&](MPI_Comm comm, const Box& block, const fs::path& file) {
    CheckpointReader reader(comm, file, grid, block);
    const std::vector<double> whole = reader.array("field0", q);
    EXPECT_EQ(bitMismatches(whole, interleaved(grid, block, q, 0)), 0);
    std::vector<double> values(std::size_t(block.cells()), -1.0), want(values.size());
    int mismatches = 0;
    for (int c = 0; c < q; ++c) {
      reader.arrayComponent("field0", q, c, values.data());
      for (std::size_t n = 0; n < values.size(); ++n) want[n] = whole[c + q * n];
      mismatches += bitMismatches(values, want);
    }
    EXPECT_EQ(mismatches, 0) << file;
    reader.arrayComponent("field1", 1, 0, values.data());
    EXPECT_EQ(bitMismatches(values, reader.array("field1", 1)), 0);
  };
  componentsOfArray(MPI_COMM_WORLD, box, a);
  componentsOfArray(MPI_COMM_WORLD, box, b);
  if (rank == 0) componentsOfArray(MPI_COMM_SELF, blockOf(grid, 0, 1), b);

  // The checks of array(): a missing array, another number of components (every rank throws,
  // naming the file).
  CheckpointReader reader(MPI_COMM_WORLD, b, grid, box);
  std::vector<double> values(std::size_t(box.cells()));
  auto message = [&](const char* name, int components) {
    try {
      reader.arrayComponent(name, components, 0, values.data());
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string missing = message("absent", q);
  EXPECT_NE(missing.find(b.string()), std::string::npos) << missing;
  EXPECT_NE(missing.find("the checkpoint has no array absent"), std::string::npos) << missing;
  const std::string shape = message("field0", q + 1);
  EXPECT_NE(shape.find(b.string()), std::string::npos) << shape;
  EXPECT_NE(shape.find("array field0 is not"), std::string::npos) << shape;
  EXPECT_THROW(reader.arrayComponent("field0", q, q, values.data()), std::invalid_argument);
}

TEST(FieldFill, CheckpointWithFillIsThatWithDataAndReadsByComponent2D) {
  checkpointsAgree(kGrid2d, 9);
}

TEST(FieldFill, CheckpointWithFillIsThatWithDataAndReadsByComponent3D) {
  checkpointsAgree(kGrid3d, 19);
}

TEST(FieldFill, Hdf5FieldsRefusesAFieldWithNeitherDataNorFill) {
  const Box box = blockOf(kGrid2d, rankOf(MPI_COMM_WORLD), sizeOf(MPI_COMM_WORLD));
  ScratchDir scratch("field_fill");
  lbdem::io::Hdf5Fields out(MPI_COMM_WORLD, scratch.path, "f", kGrid2d, box);
  CellField neither;
  neither.name = "empty";
  EXPECT_THROW(out.write(1, 0.0, {neither}), std::runtime_error);
}

}  // namespace
