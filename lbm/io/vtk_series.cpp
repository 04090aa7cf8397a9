// VtkSeries: VTK XML ImageData pieces (vtkXMLImageDataWriter), a hand-written .pvti index of
// the pieces under MPI, and the .pvd collection that ParaView opens.
//
// 3D: the same files with a z extent; a 2D grid (nz = 1) keeps the z extent 0 0.
//
// Units: every field "<f>" is accompanied by a one-value vtkStringArray named "<f>_units" in
// the FieldData of each .vti piece (vtkXMLPImageDataReader passes it on from the pieces).

#include <fmt/format.h>
#include <vtkCellData.h>
#include <vtkDoubleArray.h>
#include <vtkErrorCode.h>
#include <vtkFieldData.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkStringArray.h>
#include <vtkXMLImageDataWriter.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <system_error>

#include "checked_write.h"
#include "collective.h"
#include "field_output.h"
#include "vtk_files.h"

namespace lbdem::io {

namespace fs = std::filesystem;

using detail::littleEndian;
using detail::pvdText;
using detail::tmpName;
using detail::writeTextAtomic;
using detail::xmlEscape;

namespace {

// Writes the local block as one .vti file (via a temporary name); returns an error or "".
std::string writePiece(const fs::path& path, const GridGeometry& grid, const lbm::Box& box,
                       const std::vector<CellField>& fields) {
  vtkNew<vtkImageData> image;
  const int z0 = grid.is3d() ? box.z0 : 0, z1 = grid.is3d() ? box.z0 + box.nz : 0;
  image->SetExtent(box.x0, box.x0 + box.nx, box.y0, box.y0 + box.ny, z0, z1);
  image->SetSpacing(grid.dx, grid.dx, grid.dx);
  image->SetOrigin(0.0, 0.0, 0.0);
  const vtkIdType cells = box.cells();
  for (const CellField& f : fields) {
    vtkNew<vtkDoubleArray> array;
    array->SetName(f.name.c_str());
    array->SetNumberOfComponents(f.components);
    if (f.data) {
      // The caller's values themselves, not a copy: save = 1, so VTK never frees or reallocates
      // them; the writer only reads them (and the array is gone when this function returns).
      array->SetArray(const_cast<double*>(f.data), cells * f.components, 1);
    } else {
      // The interleaved array the caller's data would be, one component at a time: a scalar
      // straight into the array, a vector through a buffer of one component.
      array->SetNumberOfTuples(cells);
      double* values = array->GetPointer(0);
      try {
        if (f.components == 1) {
          f.fill(0, values);
        } else {
          std::vector<double> component(static_cast<std::size_t>(cells));
          for (int c = 0; c < f.components; ++c) {
            f.fill(c, component.data());
            for (vtkIdType k = 0; k < cells; ++k) values[c + f.components * k] = component[k];
          }
        }
      } catch (const std::exception& e) {  // reported on every rank by agree(), not thrown here
        return fmt::format("VtkSeries: field {}: {}", f.name, e.what());
      }
    }
    image->GetCellData()->AddArray(array);

    vtkNew<vtkStringArray> units;
    units->SetName((f.name + "_units").c_str());
    units->InsertNextValue(f.units);
    image->GetFieldData()->AddArray(units);
  }

  const fs::path tmp = tmpName(path);
  silenceLibraryErrors();
  vtkNew<vtkXMLImageDataWriter> writer;
  writer->SetFileName(tmp.c_str());
  writer->SetInputData(image);
  writer->SetDataModeToAppended();
  writer->EncodeAppendedDataOff();
  writer->SetCompressorTypeToZLib();
  writer->SetHeaderTypeToUInt64();
  errno = 0;
  if (writer->Write() != 1 || writer->GetErrorCode() != 0) {
    const int err = writer->GetErrorCode() == vtkErrorCode::OutOfDiskSpaceError ? ENOSPC : errno;
    std::error_code ignore;
    fs::remove(tmp, ignore);
    return writeFailure(path, err);
  }
  try {
    commitFile(tmp, path);
  } catch (const WriteError& e) {
    return e.what();
  }
  return {};
}

// The text of a .pvti file that lists the pieces (extents as x0 x1 y0 y1 z0 z1, sources
// relative).
std::string pvtiText(const GridGeometry& grid, const std::vector<CellField>& fields,
                     const std::vector<int>& extents, const std::vector<std::string>& sources) {
  const std::string dx = fmt::format("{}", grid.dx);  // shortest exact decimal
  std::string s = fmt::format(
      "<?xml version=\"1.0\"?>\n"
      "<VTKFile type=\"PImageData\" version=\"1.0\" byte_order=\"{}\" header_type=\"UInt64\">\n"
      "  <PImageData WholeExtent=\"0 {} 0 {} 0 {}\" GhostLevel=\"0\" Origin=\"0 0 0\" "
      "Spacing=\"{} {} {}\" Direction=\"1 0 0 0 1 0 0 0 1\">\n"
      "    <PCellData>\n",
      littleEndian() ? "LittleEndian" : "BigEndian", grid.nx, grid.ny, grid.is3d() ? grid.nz : 0,
      dx, dx, dx);
  for (const CellField& f : fields) {
    s += fmt::format("      <PDataArray type=\"Float64\" Name=\"{}\" NumberOfComponents=\"{}\"/>\n",
                     xmlEscape(f.name), f.components);
  }
  s += "    </PCellData>\n";
  for (std::size_t r = 0; r < sources.size(); ++r) {
    const int* e = &extents[6 * r];
    s += fmt::format("    <Piece Extent=\"{} {} {} {} {} {}\" Source=\"{}\"/>\n", e[0], e[1], e[2],
                     e[3], e[4], e[5], xmlEscape(sources[r]));
  }
  s += "  </PImageData>\n</VTKFile>\n";
  return s;
}

void agree(MPI_Comm comm, const std::string& localError) {
  detail::agree(comm, localError, "VtkSeries");
}

// Checks the fields passed by the caller; returns an error or "".
std::string checkFields(const std::vector<CellField>& fields) {
  for (const CellField& f : fields) {
    if (f.name.empty()) return "VtkSeries: a field has no name";
    if (f.components < 1) return fmt::format("VtkSeries: field {} has no components", f.name);
    if (!f.data && !f.fill) return fmt::format("VtkSeries: field {} has no data", f.name);
  }
  return {};
}

}  // namespace

VtkSeries::VtkSeries(MPI_Comm comm, std::filesystem::path dir, std::string name, GridGeometry grid,
                     lbm::Box local)
    : BlockWriter("VtkSeries", comm, std::move(dir), std::move(name), grid, local) {}

std::filesystem::path VtkSeries::pvdPath() const { return dir_ / (name_ + ".pvd"); }

void VtkSeries::write(long step, double time, const std::vector<CellField>& fields) {
  int rank = 0, size = 1;
  MPI_Comm_rank(comm_, &rank);
  MPI_Comm_size(comm_, &size);
  const std::string stem = fmt::format("{}_{:08d}", name_, step);
  const std::string file = size == 1 ? stem + ".vti" : stem + ".pvti";

  std::string error = checkFields(fields);
  if (error.empty() && rank == 0) {
    std::error_code ec;
    fs::create_directories(size == 1 ? dir_ : dir_ / stem, ec);
    if (ec)
      error = fmt::format("VtkSeries: cannot create {}: {}", (dir_ / stem).string(), ec.message());
  }
  agree(comm_, error);

  const std::string pieceFile = size == 1 ? file : fmt::format("{}/piece_{}.vti", stem, rank);
  agree(comm_, writePiece(dir_ / pieceFile, grid_, local_, fields));

  // Every piece exists now (agree() is a barrier); rank 0 writes the index files.
  const bool d3 = grid_.is3d();
  const int extent[6] = {local_.x0,          local_.x0 + local_.nx,
                         local_.y0,          local_.y0 + local_.ny,
                         d3 ? local_.z0 : 0, d3 ? local_.z0 + local_.nz : 0};
  std::vector<int> extents(rank == 0 ? 6 * size : 0);
  MPI_Gather(extent, 6, MPI_INT, extents.data(), 6, MPI_INT, 0, comm_);

  auto entry = std::find_if(entries_.begin(), entries_.end(),
                            [&](const auto& e) { return e.second == file; });
  if (entry != entries_.end()) {
    entry->first = time;
  } else {
    entries_.emplace_back(time, file);
  }

  if (rank == 0) {
    if (size > 1) {
      std::vector<std::string> sources;
      for (int r = 0; r < size; ++r) sources.push_back(fmt::format("{}/piece_{}.vti", stem, r));
      error = writeTextAtomic(dir_ / file, pvtiText(grid_, fields, extents, sources));
    }
    if (error.empty()) error = writeTextAtomic(pvdPath(), pvdText(entries_));
  }
  agree(comm_, error);
}

void VtkSeries::resume(double time) {
  entries_.clear();
  for (const auto& entry : detail::readPvd(pvdPath())) {
    if (entry.first <= time * (1.0 + 1e-12)) entries_.push_back(entry);
  }
}

}  // namespace lbdem::io
