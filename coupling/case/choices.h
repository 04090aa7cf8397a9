#pragma once
// The text of each choice a case file makes, in one table per enum: the reader turns the text
// into the enum once, and the resolved case, the summary and the messages turn it back.

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "boundary.h"
#include "collision.h"
#include "decomposition.h"
#include "immersed_boundary.h"
#include "precision.h"

namespace lbdem::coupling {

enum class ParticleMotion { Fixed, Prescribed };
enum class PackingSource { None, Liggghts, File, Image, Voxels };
enum class VoxelLevels { Threshold, SolidFraction };
enum class PorosityOf { Contact, Hydraulic };
enum class ImageMethod { Distance, Hough };
enum class IrrigationMapping { Superficial, Slab };
enum class IrrigationInlet { Pressure, Velocity };
enum class TracerInjection { Pulse, Step };
enum class LeachModel { ShrinkingCore, ShrinkingParticle };

template <class E>
struct Choices;

template <class E, std::size_t N>
using ChoiceTable = std::array<std::pair<E, std::string_view>, N>;

template <>
struct Choices<lbm::CollisionModel> {
  static constexpr ChoiceTable<lbm::CollisionModel, 2> table{
      {{lbm::CollisionModel::Bgk, "bgk"}, {lbm::CollisionModel::Trt, "trt"}}};
};
template <>
struct Choices<lbm::EquilibriumModel> {
  static constexpr ChoiceTable<lbm::EquilibriumModel, 2> table{
      {{lbm::EquilibriumModel::Compressible, "compressible"},
       {lbm::EquilibriumModel::Incompressible, "incompressible"}}};
};
template <>
struct Choices<lbm::Precision> {
  static constexpr ChoiceTable<lbm::Precision, 2> table{
      {{lbm::Precision::Double, "double"}, {lbm::Precision::Single, "single"}}};
};
template <>
struct Choices<lbm::BoundaryType> {
  static constexpr ChoiceTable<lbm::BoundaryType, 4> table{
      {{lbm::BoundaryType::Wall, "wall"},
       {lbm::BoundaryType::Periodic, "periodic"},
       {lbm::BoundaryType::Pressure, "pressure"},
       {lbm::BoundaryType::Velocity, "velocity"}}};
};
template <>
struct Choices<lbm::Profile> {
  static constexpr ChoiceTable<lbm::Profile, 2> table{
      {{lbm::Profile::Uniform, "uniform"}, {lbm::Profile::Parabolic, "parabolic"}}};
};
template <>
struct Choices<lbm::Side> {
  // back (z = 0) and front (z = depth) are a 3D case's (validateSides refuses them in 2D).
  static constexpr ChoiceTable<lbm::Side, 6> table{{{lbm::Side::Left, "left"},
                                                    {lbm::Side::Right, "right"},
                                                    {lbm::Side::Bottom, "bottom"},
                                                    {lbm::Side::Top, "top"},
                                                    {lbm::Side::Back, "back"},
                                                    {lbm::Side::Front, "front"}}};
};
template <>
struct Choices<lbm::SolidOperator> {
  static constexpr ChoiceTable<lbm::SolidOperator, 2> table{
      {{lbm::SolidOperator::NobleTorczynski, "noble_torczynski"},
       {lbm::SolidOperator::Superposition, "superposition"}}};
};
template <>
struct Choices<lbm::SolidWeighting> {
  static constexpr ChoiceTable<lbm::SolidWeighting, 2> table{
      {{lbm::SolidWeighting::TauDependent, "tau"}, {lbm::SolidWeighting::Fraction, "fraction"}}};
};
template <>
struct Choices<ParticleMotion> {
  static constexpr ChoiceTable<ParticleMotion, 2> table{
      {{ParticleMotion::Fixed, "fixed"}, {ParticleMotion::Prescribed, "prescribed"}}};
};
// PackingSource::None has no text: the key is absent.
template <>
struct Choices<PackingSource> {
  static constexpr ChoiceTable<PackingSource, 4> table{{{PackingSource::Liggghts, "liggghts"},
                                                        {PackingSource::File, "file"},
                                                        {PackingSource::Image, "image"},
                                                        {PackingSource::Voxels, "voxels"}}};
};
template <>
struct Choices<VoxelLevels> {
  static constexpr ChoiceTable<VoxelLevels, 2> table{
      {{VoxelLevels::Threshold, "threshold"}, {VoxelLevels::SolidFraction, "solid_fraction"}}};
};
template <>
struct Choices<PorosityOf> {
  static constexpr ChoiceTable<PorosityOf, 2> table{
      {{PorosityOf::Contact, "contact"}, {PorosityOf::Hydraulic, "hydraulic"}}};
};
template <>
struct Choices<ImageMethod> {
  static constexpr ChoiceTable<ImageMethod, 2> table{
      {{ImageMethod::Distance, "distance"}, {ImageMethod::Hough, "hough"}}};
};
template <>
struct Choices<IrrigationMapping> {
  static constexpr ChoiceTable<IrrigationMapping, 2> table{
      {{IrrigationMapping::Superficial, "superficial"}, {IrrigationMapping::Slab, "slab"}}};
};
template <>
struct Choices<TracerInjection> {
  static constexpr ChoiceTable<TracerInjection, 2> table{
      {{TracerInjection::Pulse, "pulse"}, {TracerInjection::Step, "step"}}};
};
template <>
struct Choices<LeachModel> {
  static constexpr ChoiceTable<LeachModel, 2> table{
      {{LeachModel::ShrinkingCore, "shrinking_core"},
       {LeachModel::ShrinkingParticle, "shrinking_particle"}}};
};
template <>
struct Choices<IrrigationInlet> {
  static constexpr ChoiceTable<IrrigationInlet, 2> table{
      {{IrrigationInlet::Pressure, "pressure"}, {IrrigationInlet::Velocity, "velocity"}}};
};

// The text of a choice ("" for one without, such as PackingSource::None).
template <class E>
std::string choiceName(E value) {
  for (const auto& [v, text] : Choices<E>::table) {
    if (v == value) return std::string(text);
  }
  return {};
}

// Every text a key of this choice accepts, in the table's order.
template <class E>
std::vector<std::string> choiceNames() {
  std::vector<std::string> out;
  for (const auto& entry : Choices<E>::table) out.emplace_back(entry.second);
  return out;
}

template <class E>
std::optional<E> parseChoice(std::string_view text) {
  for (const auto& [v, name] : Choices<E>::table) {
    if (name == text) return v;
  }
  return std::nullopt;
}

}  // namespace lbdem::coupling
