#pragma once
// Strict checks of a URDF document, before urdfdom reads it. urdfdom (and
// TinyXML under it) must never see a file that could crash it or that it
// would read only in part:
//
// - check_urdf_text: size and element nesting within limits, by a linear
//   scan of the text (TinyXML recurses once per nesting level: 10^5 unclosed
//   elements overflow the stack before any parser could answer);
// - check_urdf_document: every element urdfdom or splitloop reads carries
//   only the attributes URDF defines for it, each numeric attribute parses
//   completely as finite numbers (one, three or four of them), required
//   attributes are present, and singular children (<origin>, <mass>, <limit>,
//   ...) appear at most once. A typo (<dynamcis>, effrot=) or a value like
//   "heavy" is refused instead of silently becoming a default.
//
// Each refusal is one splitloop::Error: file, line, element, attribute, what
// was expected and what was found.

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

class TiXmlDocument;
class TiXmlElement;

namespace splitloop::dynamics::detail {

inline constexpr std::size_t kMaxUrdfBytes = 16u << 20;  // 16 MiB: far beyond any arm
inline constexpr int kMaxUrdfDepth = 32;               // robot/link/visual/geometry/mesh is 5 deep
inline constexpr std::size_t kMaxUrdfElements = 4096;  // links, joints: far beyond any arm

/// `<joint name="j1">`: an element as a message names it.
std::string label(const TiXmlElement& e);
/// Whitespace as XML attributes separate numbers with.
bool is_space(char c);
/// Parses a whole token as a finite double (locale-independent); false otherwise.
bool parse_number(std::string_view token, double& out);

void check_urdf_text(const std::string& xml, const std::string& origin);
void check_urdf_document(const TiXmlDocument& doc, const std::string& origin);
/// What a checked document says that no arm means: values that are most
/// likely in another unit (limits in degrees, velocities in deg/s, lengths in
/// mm, rpy in degrees, masses in grams, inertias in kg mm^2), one message per
/// value naming the file, the line, the element and the unit probably meant.
std::vector<std::string> plausibility(const TiXmlDocument& doc,
                                      const std::string& origin);  // urdf_plausibility.cpp

}  // namespace splitloop::dynamics::detail
