// Hostile and mistaken robot descriptions, as classes rather than examples:
// every numeric attribute of the shipped robots replaced by every kind of
// bad value, typos in element and attribute names, repeated elements, and
// nesting that would overflow an XML parser's stack. Each is refused with one
// message that names the file, the element, the attribute, what was expected
// and what was found; none crashes, none loads a silently different model.

#include <cctype>
#include <fstream>

#include "splitloop/core/error.hpp"
#include "splitloop/dynamics/algorithms.hpp"
#include "splitloop/dynamics/urdf.hpp"
#include "support/test_support.hpp"

namespace splitloop::dynamics {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

std::string read_text(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

std::string parse_error(const std::string& xml) {
  return test::error_of([&] { (void)Model(parse_urdf_spec(xml, "robot.urdf")); });
}

/// Every attribute occurrence name="value" in a document, with its element.
struct Occurrence {
  std::size_t value_begin, value_end;  // the value's bytes
  std::string element, attribute, value;
};

bool name_char(char c) {
  return std::isalpha(static_cast<unsigned char>(c)) || c == '_' || c == ':';
}

/// A plain scan, not std::regex: GCC 12 warns inside <regex> under the sanitizers.
std::vector<Occurrence> attributes(const std::string& xml) {
  std::vector<Occurrence> out;
  for (std::size_t lt = xml.find('<'); lt != std::string::npos; lt = xml.find('<', lt + 1)) {
    std::size_t at = lt + 1;
    while (at < xml.size() && name_char(xml[at]) && xml[at] != ':') ++at;
    const std::string element = xml.substr(lt + 1, at - lt - 1);
    const std::size_t gt = xml.find_first_of("<>", at);
    if (element.empty() || gt == std::string::npos || xml[gt] != '>') continue;
    while (at < gt) {
      const std::size_t name_begin = at;
      while (at < gt && name_char(xml[at])) ++at;
      if (at > name_begin && at + 1 < gt && xml[at] == '=' && xml[at + 1] == '"') {
        const std::size_t value_begin = at + 2;
        const std::size_t value_end = xml.find('"', value_begin);
        if (value_end == std::string::npos || value_end > gt) break;
        out.push_back({value_begin, value_end, element, xml.substr(name_begin, at - name_begin),
                       xml.substr(value_begin, value_end - value_begin)});
        at = value_end + 1;
      } else {
        ++at;
      }
    }
  }
  return out;
}

bool numeric(const Occurrence& o) {
  for (const char* text : {"name", "type", "link", "filename", "joint", "version"})
    if (o.attribute == text) return false;
  return true;
}

class EveryNumericAttribute : public ::testing::TestWithParam<const char*> {};

// The defect this class came from: <mass value="heavy"/> was read as a link
// without inertial (mass 0) and gave a wrong B without a word.
TEST_P(EveryNumericAttribute, RefusesEveryMalformedValue) {
  const std::string good = read_text(test::robot_path(GetParam()));
  ASSERT_TRUE(parse_error(good).empty());
  std::size_t cases = 0;
  for (const Occurrence& o : attributes(good)) {
    if (!numeric(o)) continue;
    const int count = static_cast<int>(std::count(o.value.begin(), o.value.end(), ' ')) + 1;
    std::vector<std::string> bad = {"heavy", "",     "1.5x", "nan",   "inf", "-inf",
                                    "1e999", "0x10", "1,5",  "1.2.3", "- 1", "--1"};
    if (count == 1) {
      bad.push_back("1 2");
    } else {
      bad.push_back(std::string("1 ") + std::string(static_cast<std::size_t>(count - 1) * 2, ' '));
      bad.push_back("1 2");                                         // too few
      bad.push_back(std::string(o.value) + " 4");                   // too many
      bad.push_back("1 two" + std::string(count > 2 ? " 3" : ""));  // a word among numbers
    }
    for (const std::string& b : bad) {
      std::string xml = good;
      xml.replace(o.value_begin, o.value_end - o.value_begin, b);
      const std::string msg = parse_error(xml);
      ++cases;
      ASSERT_FALSE(msg.empty()) << "<" << o.element << " " << o.attribute << "=\"" << b
                                << "\"> was accepted";
      EXPECT_THAT(msg, HasSubstr("robot.urdf:")) << msg;
      EXPECT_THAT(msg, HasSubstr("<" + o.element)) << msg;
      EXPECT_THAT(msg, HasSubstr(" " + o.attribute + ": expected")) << msg;
      EXPECT_THAT(msg, HasSubstr(b.empty() ? "found nothing" : "found '" + b + "'")) << msg;
    }
  }
  std::cout << "[ measured ] " << cases << " malformed values refused\n";
  EXPECT_GT(cases, 100u);
}

TEST_P(EveryNumericAttribute, ReadsEveryValueAsWritten) {
  // the other half of the class: a well-formed file loads with the values it holds
  const Model m = load_urdf(test::robot_path(GetParam()));
  const std::string xml = read_text(test::robot_path(GetParam()));
  for (const Occurrence& o : attributes(xml)) {
    if (o.element != "mass") continue;
    bool found = false;
    for (int i = 0; i < m.nv(); ++i)
      found |= m.joint(i).inertial.mass >= std::stod(o.value) - 1e-12;
    EXPECT_TRUE(found) << "mass " << o.value;
  }
  EXPECT_GT(m.total_mass(), 0.0);
}

INSTANTIATE_TEST_SUITE_P(ShippedRobots, EveryNumericAttribute,
                         ::testing::Values("smart3s2_planar.urdf", "panda.urdf"),
                         test::FileStemName{});

const char* const kArm = R"(<robot name="arm">
  <link name="base"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="10" velocity="2"/>
    <dynamics damping="0.5" friction="0.1"/>
  </joint>
  <link name="l1">
    <inertial><origin xyz="0.1 0 0"/><mass value="2"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>
    <visual><geometry><box size="0.1 0.1 0.1"/></geometry></visual>
  </link>
</robot>)";

std::string with(const std::string& from, const std::string& to) {
  std::string xml = kArm;
  const std::size_t at = xml.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return xml.replace(at, from.size(), to);
}

TEST(UrdfStrict, TheTemplateLoads) { EXPECT_EQ(parse_error(kArm), ""); }

TEST(UrdfStrict, UnknownAttributesAreTyposNotDefaults) {
  // damping would have silently become 0
  EXPECT_THAT(parse_error(with("damping=", "dampnig=")),
              AllOf(HasSubstr("robot.urdf:7: <joint name=\"j1\"> <dynamics>"),
                    HasSubstr("expected attributes damping, friction"), HasSubstr("'dampnig'")));
  EXPECT_THAT(parse_error(with("effort=", "effrot=")), HasSubstr("'effrot'"));
  EXPECT_THAT(parse_error(with("<mass value", "<mass kg")),
              AllOf(HasSubstr("<mass>"), HasSubstr("'kg'")));
}

TEST(UrdfStrict, UnknownChildElementsAreTyposNotDefaults) {
  EXPECT_THAT(parse_error(with("<dynamics ", "<dynamcis ")),
              AllOf(HasSubstr("<joint name=\"j1\">"), HasSubstr("child elements origin"),
                    HasSubstr("found <dynamcis>")));
  EXPECT_THAT(parse_error(with("<inertia ", "<inertia_tensor ")),
              AllOf(HasSubstr("<inertial>"), HasSubstr("<inertia_tensor>")));
}

TEST(UrdfStrict, ExtensionsAtTheTopLevelAreIgnored) {
  EXPECT_EQ(parse_error(with("</robot>",
                             "<gazebo reference=\"l1\"><anything x=\"y\"/></gazebo>"
                             "<transmission name=\"t\"><type>x</type></transmission>"
                             "</robot>")),
            "");
}

TEST(UrdfStrict, SingularElementsAppearOnce) {
  // urdfdom reads the first and drops the second without a word
  EXPECT_THAT(parse_error(with("<mass value=\"2\"/>", "<mass value=\"2\"/><mass value=\"20\"/>")),
              AllOf(HasSubstr("at most one <mass>"), HasSubstr("the first is at line 10")));
  for (const char* element :
       {"<axis xyz=\"0 0 1\"/>", "<dynamics damping=\"0.5\" friction=\"0.1\"/>",
        "<limit lower=\"-1\" upper=\"1\" effort=\"10\" velocity=\"2\"/>"}) {
    const std::string e = element;
    EXPECT_THAT(parse_error(with(e, e + e)), HasSubstr("at most one <")) << e;
  }
  EXPECT_THAT(parse_error(with("<inertial>",
                               "<inertial><mass value=\"1\"/><inertia ixx=\"1\" "
                               "ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/>"
                               "</inertial><inertial>")),
              HasSubstr("at most one <inertial>"));
}

TEST(UrdfStrict, RequiredPartsArePresent) {
  EXPECT_THAT(parse_error(with("<mass value=\"2\"/>", "")),
              AllOf(HasSubstr("<inertial>"), HasSubstr("expected a <mass> element, found none")));
  EXPECT_THAT(parse_error(with(" izz=\"0.1\"", "")),
              AllOf(HasSubstr("<inertia>"), HasSubstr("expected a izz attribute, found none")));
  EXPECT_THAT(parse_error(with("<parent link=\"base\"/>", "")), HasSubstr("a <parent> element"));
  EXPECT_THAT(parse_error(with("<box size=\"0.1 0.1 0.1\"/>", "")), HasSubstr("exactly one shape"));
}

TEST(UrdfStrict, AJointRangeOfOnePointIsRefused) {
  // URDF's defaults (lower = upper = 0) give a joint that cannot move
  EXPECT_THAT(parse_error(with("lower=\"-1\" upper=\"1\" ", "")),
              AllOf(HasSubstr("<joint name=\"j1\"> <limit>"), HasSubstr("lower < upper")));
}

TEST(UrdfStrict, PhysicallyImpossibleValuesAreNamed) {
  EXPECT_THAT(parse_error(with("friction=\"0.1\"", "friction=\"-0.1\"")),
              HasSubstr("friction >= 0"));
  EXPECT_THAT(parse_error(with("effort=\"10\"", "effort=\"0\"")), HasSubstr("<limit effort>"));
}

TEST(UrdfTree, LinksAndJointsFormOneTree) {
  const std::string second =
      "<link name=\"l2\"><inertial><mass value=\"1\"/><inertia ixx=\"0.1\" ixy=\"0\" "
      "ixz=\"0\" iyy=\"0.1\" iyz=\"0\" izz=\"0.1\"/></inertial></link>";
  const auto joint = [](const std::string& name, const std::string& parent,
                        const std::string& child) {
    return "<joint name=\"" + name + "\" type=\"revolute\"><parent link=\"" + parent +
           "\"/><child link=\"" + child +
           "\"/><axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" "
           "velocity=\"1\"/></joint>";
  };
  const auto robot = [&](const std::string& extra) { return with("</robot>", extra + "</robot>"); };
  EXPECT_EQ(parse_error(robot(second + joint("j2", "l1", "l2"))), "");
  EXPECT_THAT(parse_error(robot("<link name=\"l1\"/>")),
              AllOf(HasSubstr("link names given once"), HasSubstr("the first is at line 9")));
  EXPECT_THAT(parse_error(robot(second + joint("j1", "l1", "l2"))),
              AllOf(HasSubstr("joint names given once"), HasSubstr("'j1' again")));
  EXPECT_THAT(parse_error(robot(second + joint("j2", "nowhere", "l2"))),
              AllOf(HasSubstr("<joint name=\"j2\"> <parent link>"), HasSubstr("'nowhere'")));
  EXPECT_THAT(parse_error(robot(second + joint("j2", "l1", "ghost"))),
              AllOf(HasSubstr("<child link>"), HasSubstr("'ghost'")));
  EXPECT_THAT(
      parse_error(robot(second + joint("j2", "base", "l1"))),
      AllOf(HasSubstr("a link that no other joint moves"), HasSubstr("<joint name=\"j1\">")));
  EXPECT_THAT(parse_error(robot(second)),
              AllOf(HasSubstr("one root link"), HasSubstr("'base', 'l2'")));
  // a cycle (the fuzzer's find: urdfdom gives up on it and never frees its links)
  EXPECT_THAT(parse_error(robot(second + joint("j2", "l1", "l2") + "<link name=\"l3\"/>" +
                                joint("j3", "l3", "l3"))),
              AllOf(HasSubstr("<link name=\"l3\">"), HasSubstr("on a cycle of joints")));
  std::string cycle = kArm;
  cycle.replace(cycle.find("<child link=\"l1\"/>"), 19, "<child link=\"base\"/>");
  EXPECT_THAT(parse_error(cycle),
              AllOf(HasSubstr("<link name=\"base\">"), HasSubstr("on a cycle of joints")));
}

// ---------------------------------------------------------------- nesting and size

TEST(UrdfNesting, TenToTheFiveUnclosedElementsAreRefusedNotACrash) {
  // the defect: TinyXML recursed once per level and overflowed the stack
  std::string xml = "<robot name=\"x\">";
  for (int i = 0; i < 100000; ++i) xml += "<a>";
  const std::string msg = parse_error(xml);
  EXPECT_THAT(msg, AllOf(HasSubstr("robot.urdf:1"), HasSubstr("nested at most 32 deep")));
}

TEST(UrdfNesting, DeepButClosedNestingInsideALinkIsRefused) {
  std::string deep;
  for (int i = 0; i < 40; ++i) deep += "<x>";
  for (int i = 0; i < 40; ++i) deep += "</x>";
  EXPECT_THAT(parse_error(with("</link>\n</robot>", deep + "</link>\n</robot>")),
              HasSubstr("nested at most 32 deep"));
}

TEST(UrdfNesting, MarkupInCommentsCdataAndQuotesIsNotNesting) {
  std::string noise = "<!-- ";
  for (int i = 0; i < 1000; ++i) noise += "<a>";
  noise += " --><![CDATA[";
  for (int i = 0; i < 1000; ++i) noise += "<b>";
  noise += "]]>";
  std::string xml = with("<link name=\"base\"/>", noise + "<link name=\"base\"/>");
  EXPECT_EQ(parse_error(xml), "");
  // a '>' inside a quoted value does not end the tag
  EXPECT_EQ(parse_error(with("name=\"arm\"", "name=\"a&gt;b\"")), "");
}

TEST(UrdfNesting, SelfClosedElementsDoNotNest) {
  std::string many;
  for (int i = 0; i < 5000; ++i) many += "<gazebo/>";
  EXPECT_EQ(parse_error(with("</robot>", many + "</robot>")), "");
}

// The fuzzer's find: a UTF-8 lead byte at the very end made TinyXML read past the text.
TEST(UrdfText, OnlyWellFormedUtf8WithoutNulReachesTheParser) {
  const std::string xml = kArm;
  const std::size_t cut = xml.find("<joint name=\"j1\"") + 15;
  EXPECT_THAT(parse_error(xml.substr(0, cut) + "\xf4" + "2\""),
              AllOf(HasSubstr("robot.urdf:3"), HasSubstr("expected UTF-8 text"),
                    HasSubstr("an invalid byte (0xf4)")));
  for (const std::string& bad : {std::string("\xc0\x80"), std::string("\xed"), std::string("\x80"),
                                 std::string("\xf8\x88\x80\x80\x80"), std::string(1, '\0')}) {
    std::string x = xml;
    x.insert(x.find("arm"), bad);
    EXPECT_THAT(parse_error(x), HasSubstr("expected UTF-8 text")) << bad.size();
  }
  std::string fine = xml;
  fine.insert(fine.find("<link name=\"base\"/>"),
              "<!-- Gelenk \xc3\xa4 \xe2\x82\xac \xf0\x9f\xa4\x96 -->");
  EXPECT_EQ(parse_error(fine), "");
}

TEST(UrdfStrict, AJointTypeTypoNamesTheLineAndTheValidTypes) {
  EXPECT_THAT(
      parse_error(with("type=\"revolute\"", "type=\"revolut\"")),
      AllOf(HasSubstr("robot.urdf:3: <joint name=\"j1\"> type"),
            HasSubstr("expected revolute, continuous, prismatic, fixed, floating or planar"),
            HasSubstr("found 'revolut'")));
}

// Wide documents: names are checked in a hash (a list made 10^5 links cost
// 10^10 comparisons), and no arm needs more than a few thousand elements.
TEST(UrdfSize, ManyLinksAreRefusedNamingTheBound) {
  std::string many;
  for (int i = 0; i < 20000; ++i) many += "<link name=\"x" + std::to_string(i) + "\"/>";
  EXPECT_THAT(parse_error(with("</robot>", many + "</robot>")),
              AllOf(HasSubstr("at most 4096 links"), HasSubstr("more")));
  std::string joints;
  for (int i = 0; i < 5000; ++i)
    joints += "<joint name=\"f" + std::to_string(i) +
              "\" type=\"fixed\"><parent link=\"base\"/><child link=\"l1\"/></joint>";
  EXPECT_THAT(parse_error(with("</robot>", joints + "</robot>")), HasSubstr("at most 4096 joints"));
}

/// The warnings parsing `xml` gives (it must parse).
std::vector<std::string> warnings_of(const std::string& xml) {
  std::vector<std::string> w;
  EXPECT_NO_THROW((void)Model(parse_urdf_spec(xml, "robot.urdf", &w)));
  return w;
}

// Values in another unit load as written, and are named with the unit
// probably meant: each kind of slip once, at its line and element.
TEST(UrdfPlausibility, ValuesInAnotherUnitAreNamedWithTheUnitProbablyMeant) {
  const struct {
    const char* from;
    const char* to;
    std::vector<const char*> said;
  } cases[] = {
      {"upper=\"1\"",
       "upper=\"92\"",
       {"robot.urdf:6: <joint name=\"j1\"> <limit lower upper>", "degrees?", "1.606 rad"}},
      {"velocity=\"2\"", "velocity=\"180\"", {"<limit velocity>", "deg/s?", "3.142 rad/s"}},
      {"<origin xyz=\"0 0 0.1\"",
       "<origin xyz=\"0 0 100\"",
       {"robot.urdf:5: <joint name=\"j1\"> <origin xyz>", "mm?", "0.1 m"}},
      {"rpy=\"0 0 0\"", "rpy=\"0 0 90\"", {"<origin rpy>", "degrees?", "1.571 rad"}},
      {"<mass value=\"2\"/>",
       "<mass value=\"2000\"/>",
       {"<link name=\"l1\"> <mass>", "grams?", "2 kg"}},
      {"ixx=\"0.1\" ixy=\"0\" ixz=\"0\" iyy=\"0.1\" iyz=\"0\" izz=\"0.1\"",
       "ixx=\"1e5\" ixy=\"0\" ixz=\"0\" iyy=\"1e5\" iyz=\"0\" izz=\"1e5\"",
       {"<link name=\"l1\"> <inertia>", "radius of gyration", "kg mm^2"}},
  };
  EXPECT_THAT(warnings_of(kArm), testing::IsEmpty());
  for (const auto& c : cases) {
    SCOPED_TRACE(c.to);
    const std::vector<std::string> w = warnings_of(with(c.from, c.to));
    ASSERT_EQ(w.size(), 1u) << testing::PrintToString(w);
    for (const char* part : c.said) EXPECT_THAT(w[0], HasSubstr(part));
  }
}

TEST(UrdfPlausibility, TheShippedRobotsHaveNone) {
  for (const char* robot : {"smart3s2_planar.urdf", "panda.urdf", "panda_identified.urdf",
                            "ur5e.urdf", "ur5e_identified.urdf"}) {
    std::vector<std::string> w;
    (void)load_urdf(test::robot_path(robot), &w);
    EXPECT_THAT(w, testing::IsEmpty()) << robot;
  }
}

TEST(UrdfSize, AFileBeyondTheLimitIsRefusedBeforeParsing) {
  std::string xml = kArm;
  xml.insert(xml.find("</robot>"), std::string(17u << 20, ' '));
  EXPECT_THAT(parse_error(xml), HasSubstr("a URDF of at most 16 MiB"));
}

}  // namespace
}  // namespace splitloop::dynamics
