// Tests of VtkSeries and Hdf5Fields: files are read back with VTK's XML readers and with the
// HDF5 C API, on 1 rank and (through mpiexec) on 2 ranks with the rows split between them.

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

#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "field_output.h"
#include "scratch_dir.h"

namespace {

namespace fs = std::filesystem;
using lbdem::io::CellField;
using lbdem::io::GridGeometry;
using lbdem::lbm::Box;

constexpr int kNx = 13, kNy = 7;
constexpr double kDx = 2.5e-3;

int worldRank() {
  int r = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}

int worldSize() {
  int s = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &s);
  return s;
}

// This rank's block: the rows split as evenly as possible among the ranks.
Box rowBlock(int rank, int size) {
  Box b;
  b.x0 = 0;
  b.nx = kNx;
  b.y0 = int(long(kNy) * rank / size);
  b.ny = int(long(kNy) * (rank + 1) / size) - b.y0;
  return b;
}

// The analytic value written at global node (x, y), component c, of field f at step s.
double pattern(int x, int y, int c, int f, long s) {
  return 1000.0 * x + y + 0.25 * c + 0.125 * f + 1.0e5 * double(s);
}

// Local data of one field on a block, data[c + comps * (x + nx * y)].
std::vector<double> fieldData(const Box& b, int comps, int f, long s) {
  std::vector<double> d(std::size_t(b.cells()) * comps);
  for (int y = 0; y < b.ny; ++y)
    for (int x = 0; x < b.nx; ++x)
      for (int c = 0; c < comps; ++c)
        d[c + comps * (x + b.nx * std::size_t(y))] = pattern(b.x0 + x, b.y0 + y, c, f, s);
  return d;
}

// Files under dir whose name ends in ".tmp" (anywhere in the tree).
std::vector<fs::path> tmpFiles(const fs::path& dir) {
  std::vector<fs::path> found;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    if (n.size() >= 4 && n.compare(n.size() - 4, 4, ".tmp") == 0) found.push_back(e.path());
  }
  return found;
}

std::string readText(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct Fields {
  std::vector<double> density, velocity;
  std::vector<CellField> list;
};

// The two fields of one step: scalar "density" (field 0) and vector "velocity" (field 1).
Fields makeFields(const Box& b, long step) {
  Fields f;
  f.density = fieldData(b, 1, 0, step);
  f.velocity = fieldData(b, 3, 1, step);
  f.list = {{"density", 1, f.density.data(), "kg/m^3"}, {"velocity", 3, f.velocity.data(), "m/s"}};
  return f;
}

// Checks a whole-domain image read back from a .vti or .pvti file written at the given step.
void checkImage(vtkImageData* image, long step) {
  ASSERT_NE(image, nullptr);
  int ext[6];
  image->GetExtent(ext);
  EXPECT_EQ(ext[0], 0);
  EXPECT_EQ(ext[1], kNx);
  EXPECT_EQ(ext[2], 0);
  EXPECT_EQ(ext[3], kNy);
  EXPECT_EQ(ext[4], 0);
  EXPECT_EQ(ext[5], 0);
  ASSERT_EQ(image->GetNumberOfCells(), vtkIdType(kNx) * kNy);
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
    ASSERT_EQ(a->GetNumberOfTuples(), vtkIdType(kNx) * kNy);
    int mismatches = 0;
    for (int y = 0; y < kNy; ++y)
      for (int x = 0; x < kNx; ++x)
        for (int c = 0; c < comps[f]; ++c)
          if (a->GetComponent(x + vtkIdType(kNx) * y, c) != pattern(x, y, c, f, step)) ++mismatches;
    EXPECT_EQ(mismatches, 0) << names[f];

    auto* u = vtkStringArray::SafeDownCast(
        image->GetFieldData()->GetAbstractArray((std::string(names[f]) + "_units").c_str()));
    ASSERT_NE(u, nullptr) << names[f];
    ASSERT_EQ(u->GetNumberOfValues(), 1);
    EXPECT_EQ(u->GetValue(0), units[f]);
  }
}

// Root-only checks of a VTK series written at steps {0, 10, 20} with times {0, 0.5, 1.25}.
void checkVtkSeries(const fs::path& dir, const std::vector<Box>& boxes) {
  const long steps[3] = {0, 10, 20};
  const double times[3] = {0.0, 0.5, 1.25};
  const bool parallel = boxes.size() > 1;

  // The .pvd lists every step with its time, and each file it names opens.
  const fs::path pvd = dir / "flow.pvd";
  ASSERT_TRUE(fs::exists(pvd));
  const std::string text = readText(pvd);
  EXPECT_NE(text.find("type=\"Collection\""), std::string::npos);
  const std::regex dataset("<DataSet[^>]*timestep=\"([^\"]*)\"[^>]*file=\"([^\"]*)\"");
  std::vector<std::pair<double, std::string>> entries;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), dataset);
       it != std::sregex_iterator(); ++it) {
    entries.emplace_back(std::stod((*it)[1].str()), (*it)[2].str());
  }
  ASSERT_EQ(entries.size(), 3u);

  for (int k = 0; k < 3; ++k) {
    char stem[32];
    std::snprintf(stem, sizeof stem, "flow_%08ld", steps[k]);
    const std::string file = std::string(stem) + (parallel ? ".pvti" : ".vti");
    EXPECT_DOUBLE_EQ(entries[k].first, times[k]);
    EXPECT_EQ(entries[k].second, file);
    ASSERT_TRUE(fs::exists(dir / file)) << file;
    EXPECT_NE(fs::exists(dir / (std::string(stem) + ".vti")), parallel);

    if (!parallel) {
      vtkNew<vtkXMLImageDataReader> reader;
      reader->SetFileName((dir / file).c_str());
      reader->Update();
      ASSERT_EQ(reader->GetErrorCode(), 0);
      checkImage(reader->GetOutput(), steps[k]);
      continue;
    }

    vtkNew<vtkXMLPImageDataReader> reader;
    reader->SetFileName((dir / file).c_str());
    reader->Update();
    ASSERT_EQ(reader->GetErrorCode(), 0);
    ASSERT_EQ(reader->GetNumberOfPieces(), int(boxes.size()));
    checkImage(reader->GetOutput(), steps[k]);

    // Each piece alone holds exactly its rank's block.
    for (std::size_t r = 0; r < boxes.size(); ++r) {
      const fs::path piece = dir / stem / ("piece_" + std::to_string(r) + ".vti");
      ASSERT_TRUE(fs::exists(piece)) << piece;
      vtkNew<vtkXMLImageDataReader> pr;
      pr->SetFileName(piece.c_str());
      pr->Update();
      int ext[6];
      pr->GetOutput()->GetExtent(ext);
      const Box& b = boxes[r];
      EXPECT_EQ(ext[0], b.x0);
      EXPECT_EQ(ext[1], b.x0 + b.nx);
      EXPECT_EQ(ext[2], b.y0);
      EXPECT_EQ(ext[3], b.y0 + b.ny);
      EXPECT_EQ(pr->GetOutput()->GetNumberOfCells(), b.cells());
    }
  }
  EXPECT_TRUE(tmpFiles(dir).empty());
}

TEST(VtkSeries, WritesSeriesThatVtkReadsBack) {
  const int rank = worldRank(), size = worldSize();
  const Box box = rowBlock(rank, size);
  ScratchDir scratch("field_output");
  const fs::path dir = scratch.path / "vtk";  // does not exist yet: write() creates it
  lbdem::io::VtkSeries series(MPI_COMM_WORLD, dir, "flow", GridGeometry{kNx, kNy, kDx}, box);
  EXPECT_EQ(series.pvdPath(), dir / "flow.pvd");

  const long steps[3] = {0, 10, 20};
  const double times[3] = {0.0, 0.5, 1.25};
  for (int k = 0; k < 3; ++k) {
    const Fields f = makeFields(box, steps[k]);
    series.write(steps[k], times[k], f.list);
  }
  // Rewriting a step replaces its .pvd entry instead of adding one.
  const Fields again = makeFields(box, 20);
  series.write(20, 1.25, again.list);

  std::vector<Box> boxes;
  for (int r = 0; r < size; ++r) boxes.push_back(rowBlock(r, size));
  if (rank == 0) checkVtkSeries(dir, boxes);
}

// Reads a fixed- or variable-length string attribute.
std::string readStringAttribute(hid_t object, const char* name) {
  const hid_t attr = H5Aopen(object, name, H5P_DEFAULT);
  if (attr < 0) return "<missing>";
  const hid_t type = H5Aget_type(attr);
  std::string value;
  if (H5Tis_variable_str(type) > 0) {
    char* s = nullptr;
    H5Aread(attr, type, &s);
    value = s ? s : "";
    H5free_memory(s);
  } else {
    std::vector<char> buf(H5Tget_size(type) + 1, '\0');
    H5Aread(attr, type, buf.data());
    value = buf.data();
  }
  H5Tclose(type);
  H5Aclose(attr);
  return value;
}

// Reads a numeric scalar attribute converted to the given memory type.
template <typename T>
T readScalarAttribute(hid_t object, const char* name, hid_t memType) {
  T value{};
  const hid_t attr = H5Aopen(object, name, H5P_DEFAULT);
  EXPECT_GE(attr, 0) << name;
  if (attr < 0) return value;
  EXPECT_GE(H5Aread(attr, memType, &value), 0) << name;
  H5Aclose(attr);
  return value;
}

// Root-only checks of the HDF5 file written at step 42.
void checkHdf5File(const fs::path& file) {
  const hid_t fid = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(fid, 0);

  EXPECT_EQ(readScalarAttribute<long long>(fid, "step", H5T_NATIVE_LLONG), 42);
  EXPECT_DOUBLE_EQ(readScalarAttribute<double>(fid, "time", H5T_NATIVE_DOUBLE), 3.5);
  EXPECT_DOUBLE_EQ(readScalarAttribute<double>(fid, "dx", H5T_NATIVE_DOUBLE), kDx);
  EXPECT_EQ(readScalarAttribute<int>(fid, "nx", H5T_NATIVE_INT), kNx);
  EXPECT_EQ(readScalarAttribute<int>(fid, "ny", H5T_NATIVE_INT), kNy);
  EXPECT_DOUBLE_EQ(readScalarAttribute<double>(fid, "tau", H5T_NATIVE_DOUBLE), 0.8);
  EXPECT_DOUBLE_EQ(readScalarAttribute<double>(fid, "rho0", H5T_NATIVE_DOUBLE), 1000.0);

  const char* names[2] = {"density", "velocity"};
  const int comps[2] = {1, 3};
  const char* units[2] = {"kg/m^3", "m/s"};
  for (int f = 0; f < 2; ++f) {
    const hid_t dset = H5Dopen2(fid, names[f], H5P_DEFAULT);
    EXPECT_GE(dset, 0) << names[f];
    if (dset < 0) continue;
    const hid_t space = H5Dget_space(dset);
    hsize_t dims[3] = {0, 0, 0};
    const int rank = H5Sget_simple_extent_ndims(space);
    H5Sget_simple_extent_dims(space, dims, nullptr);
    H5Sclose(space);
    EXPECT_EQ(rank, comps[f] == 1 ? 2 : 3) << names[f];
    EXPECT_EQ(dims[0], hsize_t(kNy));
    EXPECT_EQ(dims[1], hsize_t(kNx));
    if (comps[f] > 1) {
      EXPECT_EQ(dims[2], hsize_t(comps[f]));
    }

    std::vector<double> data(std::size_t(kNx) * kNy * comps[f], -1.0);
    EXPECT_GE(H5Dread(dset, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()), 0);
    int mismatches = 0;
    for (int y = 0; y < kNy; ++y)
      for (int x = 0; x < kNx; ++x)
        for (int c = 0; c < comps[f]; ++c)
          if (data[c + comps[f] * (x + std::size_t(kNx) * y)] != pattern(x, y, c, f, 42))
            ++mismatches;
    EXPECT_EQ(mismatches, 0) << names[f];
    EXPECT_EQ(readStringAttribute(dset, "units"), units[f]);
    H5Dclose(dset);
  }
  H5Fclose(fid);
}

TEST(Hdf5Fields, WritesGlobalDatasetsAndAttributes) {
  const int rank = worldRank(), size = worldSize();
  const Box box = rowBlock(rank, size);
  ScratchDir scratch("field_output");
  const fs::path dir = scratch.path / "h5";
  lbdem::io::Hdf5Fields out(MPI_COMM_WORLD, dir, "fields", GridGeometry{kNx, kNy, kDx}, box);
  const Fields f = makeFields(box, 42);
  const fs::path written = out.write(42, 3.5, f.list, {{"tau", 0.8}, {"rho0", 1000.0}});
  EXPECT_EQ(written, dir / "fields_00000042.h5");

  if (rank == 0) {
    ASSERT_TRUE(fs::exists(written));
    checkHdf5File(written);
    EXPECT_TRUE(tmpFiles(dir).empty());
  }
}

TEST(Hdf5Fields, FailureThrowsNamingTheFileOnEveryRank) {
  const Box box = rowBlock(worldRank(), worldSize());
  ScratchDir scratch("field_output");
  const fs::path dir = scratch.path / "bad";
  lbdem::io::Hdf5Fields out(MPI_COMM_WORLD, dir, "dup", GridGeometry{kNx, kNy, kDx}, box);
  Fields f = makeFields(box, 1);
  f.list.push_back(f.list.front());  // the same dataset name twice makes H5Dcreate2 fail

  H5E_auto2_t func = nullptr;
  void* data = nullptr;
  H5Eget_auto2(H5E_DEFAULT, &func, &data);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  std::string message;
  try {
    out.write(1, 0.1, f.list);
  } catch (const std::runtime_error& e) {
    message = e.what();
  }
  H5Eset_auto2(H5E_DEFAULT, func, data);

  EXPECT_NE(message.find("dup_00000001.h5"), std::string::npos) << message;
  MPI_Barrier(MPI_COMM_WORLD);
  if (worldRank() == 0) {
    EXPECT_FALSE(fs::exists(dir / "dup_00000001.h5"));
    EXPECT_TRUE(tmpFiles(dir).empty());
  }
}

TEST(FieldOutput, RejectsBlockOutsideTheLattice) {
  const Box outside{kNx - 2, 0, 4, kNy};
  EXPECT_THROW(
      lbdem::io::VtkSeries(MPI_COMM_WORLD, "unused", "x", GridGeometry{kNx, kNy, kDx}, outside),
      std::invalid_argument);
  EXPECT_THROW(lbdem::io::Hdf5Fields(MPI_COMM_WORLD, "unused", "x", GridGeometry{kNx, kNy, kDx},
                                     Box{0, 0, 0, kNy}),
               std::invalid_argument);
}

}  // namespace
