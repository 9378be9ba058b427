#pragma once
// Parametric families of kitchenware (issue 18): containers the planners have never seen, drawn
// from documented ranges of real catalogue dimensions (docs/model_formats.md, "Generated
// families"). Container i of a (family, seed) draws every choice from RandomStream(seed).child(i),
// so it is the same whatever the count; the same (family, seed, count) gives byte-identical YAML.
// Seeds below kFirstBenchmarkSeed are for tests and tuning; benchmarks report on the others.

#include "decant/model/container_model.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace decant {

/// A parametric family of generated containers.
enum class ContainerFamily { Cup, Mug, StemmedGlass, Bottle, Pourer, Carton, Jug, Kettle, Jar, Bowl, Tray, Plate };

/// Every family, in the order `--family all` cycles through them.
const std::vector<ContainerFamily>& allContainerFamilies();
/// The family's name in files and on the command line ("stemmed_glass").
const char* toString(ContainerFamily family);
/// The family named `name`; throws InvalidArgument("family", ...) listing the valid names.
ContainerFamily containerFamilyFromName(const std::string& name);

/// A closed interval [lo, hi].
struct ClosedRange {
  double lo = 0.0;  ///< Lower end.
  double hi = 0.0;  ///< Upper end.
  /// True when lo <= value <= hi.
  bool contains(double value) const { return value >= lo && value <= hi; }
};

/// The documented bounds every container of a family keeps (docs/model_formats.md); the family's
/// other parameters are named constants in container_family.cpp, documented beside these.
struct FamilyRanges {
  ClosedRange width;    ///< Outer width of the collision shape named "body" (diameter, box x size) [m].
  ClosedRange height;   ///< Overall height: the top of the collision bounding box [m].
  ClosedRange mass;     ///< empty_mass [kg].
  double source_share;  ///< Probability that a container is a source (1: always, 0: always a receiver).
};
/// The documented bounds of `family`.
const FamilyRanges& familyRanges(ContainerFamily family);

/// One generated container.
struct GeneratedContainer {
  ContainerFamily family = ContainerFamily::Cup;  ///< Its family.
  std::string description;  ///< What it is, for people ("ceramic mug, 84 x 97 mm, handle on -x").
  std::string yaml;         ///< The file's text (containerYaml of `model`).
  ContainerModel model;     ///< What parseContainer reads back from `yaml` (source_file NAME.yaml).
};

/// Largest count generateContainers accepts (more describes no benchmark, only a full disk).
constexpr long long kMaxGeneratedContainers = 10000;
/// Seeds below this are for tests and tuning only; benchmarks report on seeds from it on.
constexpr std::uint64_t kFirstBenchmarkSeed = 1000;

/// Container `index` of `family` for `seed`, named "<family>_<seed>_<index>"; drawn from
/// RandomStream(seed).child(index) alone.
GeneratedContainer generateContainer(ContainerFamily family, std::uint64_t seed, std::uint64_t index);

/// Containers 0..count-1 of the family named `family`, or of every family for "all" (container i
/// is of allContainerFamilies()[i % 12]); throws InvalidArgument naming "family" (unknown, the
/// valid names listed) or "count" (outside 1..kMaxGeneratedContainers).
std::vector<GeneratedContainer> generateContainers(const std::string& family, std::uint64_t seed, long long count);

/// Writes each container to DIRECTORY/containers/NAME.yaml (a models directory `decant models
/// check --dir DIRECTORY` validates), creating the folders; returns the paths written. Refuses,
/// before writing any, with InvalidArgument("directory", ...) when a file it would write exists
/// (files of other names are left alone) or a folder cannot be created or written.
std::vector<std::string> writeGeneratedContainers(const std::vector<GeneratedContainer>& containers,
                                                  const std::string& directory);

}  // namespace decant
