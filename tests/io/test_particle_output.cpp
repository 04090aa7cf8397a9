// The particle series: .vtp files read back with VTK's own reader hold every disk's values,
// and the .pvd lists the steps.
#include <gtest/gtest.h>
#include <mpi.h>
#include <vtkDataArray.h>
#include <vtkFieldData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkStringArray.h>
#include <vtkXMLPolyDataReader.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "particle_output.h"

namespace fs = std::filesystem;
using lbdem::io::ParticleRow;
using lbdem::io::ParticleSeries;

TEST(ParticleSeries, WritesWhatVtkReadsBack) {
  const fs::path dir =
      fs::temp_directory_path() / ("lbdem_particles_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  ParticleSeries series(dir, "particles");
  std::vector<ParticleRow> rows;
  for (int k = 0; k < 5; ++k) {
    rows.push_back({100 + k, 0.01 * k, 0.02 + k * 1e-3, 0.004 + 1e-4 * k, 0.0032 + 8e-5 * k,
                    1e-3 * k, -2e-3 * k, 0.1 * k, 1e-5 * k, -3e-5 * k, 7e-9 * k});
  }
  series.write(0, 0.0, rows);
  series.write(10, 0.25, rows);

  vtkNew<vtkXMLPolyDataReader> reader;
  reader->SetFileName((dir / "particles_00000010.vtp").string().c_str());
  reader->Update();
  vtkPolyData* poly = reader->GetOutput();
  ASSERT_EQ(poly->GetNumberOfPoints(), 5);
  ASSERT_EQ(poly->GetNumberOfVerts(), 5);
  vtkPointData* pd = poly->GetPointData();
  for (int k = 0; k < 5; ++k) {
    double p[3];
    poly->GetPoint(k, p);
    EXPECT_DOUBLE_EQ(p[0], rows[k].x);
    EXPECT_DOUBLE_EQ(p[1], rows[k].y);
    EXPECT_EQ(pd->GetArray("id")->GetTuple1(k), double(rows[k].id));
    EXPECT_DOUBLE_EQ(pd->GetArray("radius")->GetTuple1(k), rows[k].radius);
    EXPECT_DOUBLE_EQ(pd->GetArray("hydraulic_radius")->GetTuple1(k), rows[k].hydraulicRadius);
    EXPECT_DOUBLE_EQ(pd->GetArray("velocity")->GetComponent(k, 1), rows[k].vy);
    EXPECT_DOUBLE_EQ(pd->GetArray("omega")->GetTuple1(k), rows[k].omega);
    EXPECT_DOUBLE_EQ(pd->GetArray("force")->GetComponent(k, 0), rows[k].fx);
    EXPECT_DOUBLE_EQ(pd->GetArray("force")->GetComponent(k, 1), rows[k].fy);
    EXPECT_DOUBLE_EQ(pd->GetArray("torque")->GetTuple1(k), rows[k].torque);
  }
  auto* units = vtkStringArray::SafeDownCast(poly->GetFieldData()->GetAbstractArray("force_units"));
  ASSERT_NE(units, nullptr);
  EXPECT_NE(units->GetValue(0).find("N/m"), std::string::npos);

  std::ifstream pvd(dir / "particles.pvd");
  std::stringstream text;
  text << pvd.rdbuf();
  EXPECT_NE(
      text.str().find("timestep=\"0.25\" group=\"\" part=\"0\" file=\"particles_00000010.vtp\""),
      std::string::npos)
      << text.str();
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_NE(e.path().extension(), ".tmp") << e.path();
  fs::remove_all(dir);
}

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  ::testing::InitGoogleTest(&argc, argv);
  const int result = RUN_ALL_TESTS();
  MPI_Finalize();
  return result;
}
