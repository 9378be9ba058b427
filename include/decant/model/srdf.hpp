#pragma once
// The part of an SRDF file (MoveIt's Semantic Robot Description Format) decant reads: the
// <disable_collisions link1=".." link2=".." reason=".."/> entries, which become allowed pairs.
// Every other element (groups, end effectors, virtual joints, passive joints) is ignored.

#include <string>
#include <vector>

namespace decant {

class RobotModel;

/// One <disable_collisions> entry.
struct SrdfDisabledCollision {
  std::string link1;   ///< First link.
  std::string link2;   ///< Second link.
  std::string reason;  ///< The reason attribute ("Adjacent", "Never", ...), empty when absent.
  int line = 0;        ///< 1-based line of the element in its file.
};

/// Reads the disabled collisions of SRDF text; `file` names it in messages. Throws ModelError
/// naming the file, the line and the attribute for malformed XML, a root other than <robot>, a
/// missing or empty link1/link2, a link the robot does not have, or a link paired with itself.
std::vector<SrdfDisabledCollision> parseSrdfDisabledCollisions(const std::string& text, const std::string& file,
                                                                const RobotModel& robot);
/// Reads an SRDF file; see parseSrdfDisabledCollisions. Throws ModelError when it cannot be read.
std::vector<SrdfDisabledCollision> loadSrdfDisabledCollisions(const std::string& path, const RobotModel& robot);

}  // namespace decant
