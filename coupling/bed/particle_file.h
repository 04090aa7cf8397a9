#pragma once
// Particle files: CSV with a header line naming the columns, one disk per line, SI units.
//   id,x,y,r[,vx,vy,omega]
// x, y: centre [m]; r: contact radius [m]; vx, vy [m/s]; omega [rad/s], counter-clockwise.
// Lines starting with '#' and blank lines are skipped. The same file feeds the fixed-bed
// mode and LIGGGHTS (see liggghts_inputs/).

#include <string>
#include <vector>

#include "dem_engine.h"

namespace lbdem::coupling {

// Throws InputError naming the file, the line and what is wrong.
std::vector<Particle> readParticleFile(const std::string& path);
// The same from the text of a particle file (tests, fuzzing); `name` stands for the file in
// messages. readParticleFile reads the file and calls this.
std::vector<Particle> parseParticleFile(const std::string& text, const std::string& name);
void writeParticleFile(const std::string& path, const std::vector<Particle>& particles);

}  // namespace lbdem::coupling
