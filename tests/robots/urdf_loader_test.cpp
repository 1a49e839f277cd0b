// URDF loading: a valid file with every joint type and extension, and a table of broken files,
// each of which must fail with a message naming the file, the line and the problem.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "robots/mesh_loader.hpp"
#include "robots/urdf_loader.hpp"

namespace safehands {
namespace {

const char* kGood = R"(<?xml version="1.0"?>
<robot name="demo">
  <link name="base">
    <inertial><origin xyz="0 0 0.05"/><mass value="2.0"/>
      <inertia ixx="0.02" iyy="0.02" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision name="base_box" safehands:tag="frame"><geometry><box size="0.2 0.2 0.1"/></geometry></collision>
  </link>
  <link name="arm">
    <inertial><origin xyz="0 0 0.1" rpy="0 0.3 0"/><mass value="0.5"/>
      <inertia ixx="0.003" iyy="0.004" izz="0.002" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0 0.1"/><geometry><cylinder radius="0.02" length="0.2"/></geometry></collision>
    <safehands:capsule name="tip" radius="0.01" length="0.05" xyz="0 0 0.2" tag="fingertip" friction="1.5" contype="2" conaffinity="3"/>
  </link>
  <link name="slider">
    <inertial><mass value="0.1"/><inertia ixx="1e-4" iyy="1e-4" izz="1e-4" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision name="ball" safehands:friction="0.4"><geometry><sphere radius="0.03"/></geometry></collision>
    <safehands:ellipsoid radii="0.03 0.03 0.04"/>
  </link>
  <link name="wheel">
    <inertial><mass value="0.1"/><inertia ixx="1e-4" iyy="1e-4" izz="1e-4" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <link name="tool"/>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="arm"/><origin xyz="0 0 0.1" rpy="0 0 0.5"/>
    <axis xyz="0 1 0"/><limit lower="-1" upper="1.5" effort="10" velocity="3"/>
    <dynamics damping="0.1" friction="0.01"/><safehands:armature value="0.002"/>
  </joint>
  <joint name="slide" type="prismatic">
    <parent link="arm"/><child link="slider"/><origin xyz="0 0 0.2"/>
    <axis xyz="0 0 1"/><limit lower="0" upper="0.1" effort="5" velocity="1"/>
    <mimic joint="shoulder" multiplier="0.05" offset="0.01"/>
  </joint>
  <joint name="spin" type="continuous">
    <parent link="arm"/><child link="wheel"/><axis xyz="1 0 0"/>
  </joint>
  <joint name="weld" type="fixed"><parent link="slider"/><child link="tool"/></joint>
  <safehands:actuator name="shoulder_servo" joint="shoulder" kp="5" kd="0.5"/>
  <safehands:coupling follower="spin" leader="shoulder" follower_coef="1" leader_coef="-2" lower="-0.1" upper="0.1"/>
  <safehands:contact_pair geom1="tip" geom2="base_box"/>
  <safehands:contact_exclude body1="slider" body2="wheel"/>
</robot>)";

TEST(UrdfLoader, LoadsEveryFeature) {
  ModelBuilder b;
  UrdfOptions opt;
  opt.prefix = "r:";
  opt.floating_base = true;
  opt.base_pos = {0, 0, 1};
  add_urdf_string(b, kGood, "good.urdf", ".", opt);
  const Model m = b.compile();
  EXPECT_EQ(m.nbody, 6);  // world + 5 links
  EXPECT_EQ(m.njnt, 4);   // free, shoulder, slide, spin (weld is fixed)
  EXPECT_EQ(m.nq, 7 + 3);
  EXPECT_EQ(m.nv, 6 + 3);
  EXPECT_EQ(m.body_name[1], "r:base");
  EXPECT_EQ(m.body_name[2], "r:arm");
  EXPECT_EQ(m.body_name[3], "r:slider");  // depth first, children in file order
  EXPECT_EQ(m.body_name[4], "r:tool");
  EXPECT_EQ(m.body_name[5], "r:wheel");
  const int sh = m.joint_id("r:shoulder");
  ASSERT_GE(sh, 0);
  EXPECT_EQ(m.jnt_type[sh], JointType::kRevolute);
  EXPECT_DOUBLE_EQ(m.jnt_range[sh][0], -1);
  EXPECT_DOUBLE_EQ(m.jnt_range[sh][1], 1.5);
  EXPECT_DOUBLE_EQ(m.dof_damping[m.jnt_dofadr[sh]], 0.1);
  EXPECT_DOUBLE_EQ(m.dof_friction[m.jnt_dofadr[sh]], 0.01);
  EXPECT_DOUBLE_EQ(m.dof_armature[m.jnt_dofadr[sh]], 0.002);
  ASSERT_EQ(m.nu, 1);
  EXPECT_EQ(m.actuator_name[0], "r:shoulder_servo");
  EXPECT_DOUBLE_EQ(m.actuator_effort_limit[0], 10);
  EXPECT_DOUBLE_EQ(m.actuator_ctrlrange[0][1], 1.5);
  ASSERT_EQ(m.ncoupling, 2);  // mimic + explicit band
  EXPECT_DOUBLE_EQ(m.coupling_leader_coef[0], -0.05);
  EXPECT_DOUBLE_EQ(m.coupling_lower[0], 0.01);
  EXPECT_DOUBLE_EQ(m.coupling_leader_coef[1], -2);
  ASSERT_EQ(m.ngeom, 5);
  EXPECT_EQ(m.geom_type[0], GeomType::kBox);
  EXPECT_EQ(m.geom_tag[0], "frame");
  EXPECT_DOUBLE_EQ(m.geom_size[0][2], 0.05);
  EXPECT_EQ(m.geom_type[2], GeomType::kCapsule);
  EXPECT_EQ(m.geom_tag[2], "fingertip");
  EXPECT_DOUBLE_EQ(m.geom_size[2][1], 0.025);
  EXPECT_EQ(m.geom_type[4], GeomType::kEllipsoid);
  // contact attributes, pairs and excludes, with the prefix on geom names
  EXPECT_EQ(m.geom_name[2], "r:tip");
  EXPECT_DOUBLE_EQ(m.geom_friction[2], 1.5);
  EXPECT_EQ(m.geom_contype[2], 2u);
  EXPECT_EQ(m.geom_conaffinity[2], 3u);
  EXPECT_DOUBLE_EQ(m.geom_friction[3], 0.4);
  EXPECT_DOUBLE_EQ(m.geom_friction[0], 1.0);
  ASSERT_EQ(m.contact_pairs.size(), 1u);
  EXPECT_EQ(m.contact_pairs[0], (std::array<int, 2>{m.geom_id("r:base_box"), m.geom_id("r:tip")}));
  ASSERT_EQ(m.contact_excludes.size(), 1u);
  EXPECT_EQ(m.contact_excludes[0], (std::array<int, 2>{m.body_id("r:slider"), m.body_id("r:wheel")}));
  // the inertial rotation is applied: arm inertia has an xz product
  EXPECT_NE(m.body_inertia[2][4], 0.0);
  EXPECT_DOUBLE_EQ(m.qpos0[2], 1.0);
}

TEST(UrdfLoader, MeshFromObjFile) {
  const auto dir = std::filesystem::temp_directory_path() / "safehands_urdf_mesh_test";
  std::filesystem::create_directories(dir / "meshes");
  std::ofstream(dir / "meshes" / "tet.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n";
  std::ofstream(dir / "m.urdf") << R"(<robot name="m"><link name="a">
    <inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><mesh filename="meshes/tet.obj" scale="2 2 2"/></geometry></collision></link></robot>)";
  const Model m = load_urdf((dir / "m.urdf").string());
  ASSERT_EQ(m.ngeom, 1);
  ASSERT_EQ(m.meshes.size(), 1u);
  EXPECT_EQ(m.meshes[0].vertices.size(), 4u);
  EXPECT_DOUBLE_EQ(m.meshes[0].vertices[1][0], 2.0);
  EXPECT_EQ(m.meshes[0].faces.size(), 4u);
}

struct BadCase {
  const char* name;
  std::string xml;
  const char* expect;  // substring of the message
  int line;            // expected line in "bad.urdf:<line>:", 0 = don't check
};

const std::string kInertial = R"(<inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial>)";
std::string link(const std::string& name) { return "<link name=\"" + name + "\">" + kInertial + "</link>\n"; }
std::string revolute(const std::string& name, const std::string& p, const std::string& c, const std::string& extra = "") {
  return "<joint name=\"" + name + "\" type=\"revolute\"><parent link=\"" + p + "\"/><child link=\"" + c +
         "\"/><axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/>" + extra + "</joint>\n";
}
std::string robot(const std::string& body) { return "<robot name=\"r\">\n" + body + "</robot>\n"; }

class UrdfErrors : public ::testing::TestWithParam<BadCase> {};

TEST_P(UrdfErrors, FailsWithMessageNamingTheProblem) {
  const BadCase& c = GetParam();
  ModelBuilder b;
  try {
    add_urdf_string(b, c.xml, "bad.urdf", ".");
    FAIL() << c.name << ": no error";
  } catch (const UrdfError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("bad.urdf"), std::string::npos) << msg;
    EXPECT_NE(msg.find(c.expect), std::string::npos) << c.name << ": " << msg;
    if (c.line > 0) {
      EXPECT_EQ(msg.rfind("bad.urdf:" + std::to_string(c.line) + ":", 0), 0u) << msg;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    Table, UrdfErrors,
    ::testing::Values(
        BadCase{"malformed_xml", "<robot name=\"r\">\n<link name=\"a\">\n</robot>", "malformed XML", 0},
        BadCase{"not_robot", "<model/>", "root element must be <robot>", 1},
        BadCase{"no_links", robot(""), "no links", 1},
        BadCase{"duplicate_link", robot(link("a") + link("a")), "duplicate link 'a'", 3},
        BadCase{"missing_link", robot(link("a") + revolute("j", "a", "ghost")), "child link 'ghost' does not exist", 3},
        BadCase{"duplicate_joint", robot(link("a") + link("b") + link("c") + revolute("j", "a", "b") + revolute("j", "a", "c")), "duplicate joint 'j'", 6},
        BadCase{"two_parents", robot(link("a") + link("b") + link("c") + revolute("j1", "a", "c") + revolute("j2", "b", "c")), "two parent joints", 6},
        BadCase{"cycle", robot(link("a") + link("b") + revolute("j1", "a", "b") + revolute("j2", "b", "a")), "cycle", 0},
        BadCase{"cycle_with_root", robot(link("r") + link("a") + link("b") + revolute("j0", "r", "a") + revolute("j1", "a", "b") + revolute("j2", "b", "a")), "two parent joints", 0},
        BadCase{"two_roots", robot(link("a") + link("b")), "one tree", 3},
        BadCase{"unknown_joint_type", robot(link("a") + link("b") + "<joint name=\"j\" type=\"ball\"><parent link=\"a\"/><child link=\"b\"/></joint>\n"), "unknown joint type 'ball'", 4},
        BadCase{"zero_axis", robot(link("a") + link("b") + "<joint name=\"j\" type=\"continuous\"><parent link=\"a\"/><child link=\"b\"/>\n<axis xyz=\"0 0 0\"/></joint>\n"), "zero axis", 5},
        BadCase{"bad_axis_text", robot(link("a") + link("b") + "<joint name=\"j\" type=\"continuous\"><parent link=\"a\"/><child link=\"b\"/><axis xyz=\"1 x 0\"/></joint>\n"), "must hold 3 number", 4},
        BadCase{"zero_mass", robot("<link name=\"a\"><inertial><mass value=\"0\"/><inertia ixx=\"1\" iyy=\"1\" izz=\"1\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>\n"), "mass must be positive", 2},
        BadCase{"negative_mass", robot("<link name=\"a\"><inertial><mass value=\"-1\"/><inertia ixx=\"1\" iyy=\"1\" izz=\"1\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>\n"), "mass must be positive", 2},
        BadCase{"inertia_not_pd", robot("<link name=\"a\"><inertial><mass value=\"1\"/><inertia ixx=\"1\" iyy=\"-1\" izz=\"1\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>\n"), "not positive definite", 2},
        BadCase{"inertia_triangle", robot("<link name=\"a\"><inertial><mass value=\"1\"/><inertia ixx=\"1\" iyy=\"1\" izz=\"3\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>\n"), "triangle inequality", 2},
        BadCase{"missing_mass", robot("<link name=\"a\"><inertial><inertia ixx=\"1\" iyy=\"1\" izz=\"1\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>\n"), "lacks <mass>", 2},
        BadCase{"limits_reversed", robot(link("a") + link("b") + "<joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/>\n<limit lower=\"1\" upper=\"-1\" effort=\"1\" velocity=\"1\"/></joint>\n"), "lower 1.000000 > upper -1.000000", 5},
        BadCase{"revolute_without_limit", robot(link("a") + link("b") + "<joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/></joint>\n"), "requires <limit>", 4},
        BadCase{"mesh_not_found", robot("<link name=\"a\">" + kInertial + "\n<collision><geometry><mesh filename=\"nowhere/x.stl\"/></geometry></collision></link>\n"), "mesh file 'nowhere/x.stl' not found", 3},
        BadCase{"unknown_geometry", robot("<link name=\"a\">" + kInertial + "<collision><geometry><capsule radius=\"1\" length=\"1\"/></geometry></collision></link>\n"), "unknown geometry <capsule>", 0},
        BadCase{"unknown_extension", robot("<link name=\"a\">" + kInertial + "\n<safehands:capsul radius=\"1\" length=\"1\"/></link>\n"), "unknown extension element <safehands:capsul>", 3},
        BadCase{"negative_armature", robot(link("a") + link("b") + revolute("j", "a", "b", "<safehands:armature value=\"-1\"/>")), "negative armature", 0},
        BadCase{"actuator_unknown_joint", robot(link("a") + "<safehands:actuator joint=\"nope\" kp=\"1\" kd=\"0\"/>\n"), "unknown joint 'nope'", 3},
        BadCase{"actuator_missing_kp", robot(link("a") + link("b") + revolute("j", "a", "b") + "<safehands:actuator joint=\"j\" kd=\"0\"/>\n"), "lacks attribute 'kp'", 5},
        BadCase{"mimic_unknown", robot(link("a") + link("b") + revolute("j", "a", "b", "<mimic joint=\"ghost\"/>")), "unknown joint 'ghost'", 0},
        BadCase{"pair_unknown_geom", robot(link("a") + "<safehands:contact_pair geom1=\"x\" geom2=\"y\"/>\n"), "unknown collision geom 'x'", 3},
        BadCase{"exclude_unknown_link", robot(link("a") + "<safehands:contact_exclude body1=\"a\" body2=\"zz\"/>\n"), "unknown link 'zz'", 3},
        BadCase{"bad_contype", robot("<link name=\"a\">" + kInertial + "\n<safehands:capsule radius=\"0.1\" length=\"0.1\" contype=\"-1\"/></link>\n"), "contype must be a non-negative integer", 3},
        BadCase{"zero_radius_capsule", robot("<link name=\"a\">" + kInertial + "\n<safehands:capsule radius=\"0\" length=\"0.1\"/></link>\n"), "size must be positive", 3},
        // numbers a parser accepts but physics cannot use (engine/model.hpp's ranges), with the line
        BadCase{"huge_mass", robot("<link name=\"a\"><inertial>\n<mass value=\"1e308\"/><inertia ixx=\"1\" iyy=\"1\" izz=\"1\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>\n"), "outside [1e-06, 1e+06]", 3},
        BadCase{"tiny_mass", robot("<link name=\"a\"><inertial>\n<mass value=\"1e-300\"/><inertia ixx=\"1e-300\" iyy=\"1e-300\" izz=\"1e-300\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>\n"), "outside [1e-06, 1e+06]", 3},
        BadCase{"huge_inertia", robot("<link name=\"a\"><inertial><mass value=\"1\"/>\n<inertia ixx=\"1e308\" iyy=\"1e308\" izz=\"1e308\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>\n"), "principal moments of inertia", 3},
        BadCase{"huge_origin", robot(link("a") + link("b") + "<joint name=\"j\" type=\"continuous\"><parent link=\"a\"/><child link=\"b\"/><origin xyz=\"1e308 0 0\"/></joint>\n"), "outside +-1000", 4},
        BadCase{"nan_inertial_origin", robot("<link name=\"a\"><inertial>\n<origin xyz=\"nan 0 0\"/><mass value=\"1\"/><inertia ixx=\"1\" iyy=\"1\" izz=\"1\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>\n"), "inertial origin", 3},
        BadCase{"huge_gain", robot(link("a") + link("b") + revolute("j", "a", "b") + "<safehands:actuator joint=\"j\" kp=\"1e308\" kd=\"0\"/>\n"), "kp, kd must lie in [0, 1000000000", 5},
        BadCase{"huge_capsule", robot("<link name=\"a\">" + kInertial + "\n<safehands:capsule radius=\"1e308\" length=\"0.1\"/></link>\n"), "outside [0.000001, 1000", 3},
        BadCase{"tiny_capsule", robot("<link name=\"a\">" + kInertial + "\n<safehands:capsule radius=\"1e-300\" length=\"0.1\"/></link>\n"), "outside [0.000001, 1000", 3},
        BadCase{"mimic_itself", robot(link("a") + link("b") + revolute("j", "a", "b", "<mimic joint=\"j\"/>")), "coupled to itself", 0},
        BadCase{"coupling_itself", robot(link("a") + link("b") + revolute("j", "a", "b") + "<safehands:coupling follower=\"j\" leader=\"j\" follower_coef=\"1\" leader_coef=\"1\" lower=\"0\" upper=\"0\"/>\n"), "coupled to itself", 5},
        BadCase{"coupling_unknown_follower", robot(link("a") + link("b") + revolute("j", "a", "b") + "<safehands:coupling follower=\"ghost\" leader=\"j\" follower_coef=\"1\" leader_coef=\"1\" lower=\"0\" upper=\"0\"/>\n"), "unknown joint 'ghost'", 5},
        BadCase{"duplicate_actuator", robot(link("a") + link("b") + revolute("j", "a", "b") + "<safehands:actuator joint=\"j\" kp=\"1\" kd=\"0\"/>\n<safehands:actuator joint=\"j\" kp=\"1\" kd=\"0\"/>\n"), "duplicate actuator name", 6},
        BadCase{"actuator_on_fixed_joint", robot(link("a") + link("b") + "<joint name=\"j\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint>\n<safehands:actuator joint=\"j\" kp=\"1\" kd=\"0\"/>\n"), "is not 1-DoF", 5},
        BadCase{"empty_link_name", robot("<link name=\"\">" + kInertial + "</link>\n"), "empty name", 2},
        // extensions where they do not belong, and misspelt extension attributes
        BadCase{"extension_in_collision", robot("<link name=\"a\">" + kInertial + "<collision><geometry><sphere radius=\"0.1\"/></geometry>\n<safehands:frction value=\"1\"/></collision></link>\n"), "unknown extension element <safehands:frction>", 3},
        BadCase{"extension_in_inertial", robot("<link name=\"a\"><inertial><mass value=\"1\"/><inertia ixx=\"1\" iyy=\"1\" izz=\"1\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/>\n<safehands:armature value=\"1\"/></inertial></link>\n"), "belongs in <joint>, not in <inertial>", 3},
        BadCase{"misspelt_collision_attribute", robot("<link name=\"a\">" + kInertial + "\n<collision safehands:frction=\"1\"><geometry><sphere radius=\"0.1\"/></geometry></collision></link>\n"), "has no attribute 'safehands:frction'", 3},
        BadCase{"misspelt_capsule_attribute", robot("<link name=\"a\">" + kInertial + "\n<safehands:capsule radius=\"0.1\" lenght=\"0.1\"/></link>\n"), "<safehands:capsule> has no attribute 'lenght'", 3},
        BadCase{"package_without_file", robot("<link name=\"a\">" + kInertial + "\n<collision><geometry><mesh filename=\"package://only\"/></geometry></collision></link>\n"), "names a package but no file", 3},
        BadCase{"percent_in_an_attribute", robot("<link name=\"a\">\n<visual><origin xyz=\"1 %s%n 0\"/><geometry><box size=\"1 1 1\"/></geometry></visual></link>\n"), "contains '%'", 3},
        BadCase{"name_decoded_otherwise", robot(link("a") + link("b") + revolute("j&3", "a", "b")), "reads differently through urdfdom", 4},
        BadCase{"floating_below_root", robot(link("a") + link("b") + link("c") + revolute("j", "a", "b") + "<joint name=\"f\" type=\"floating\"><parent link=\"b\"/><child link=\"c\"/></joint>\n"), "floating joint must attach", 6}),
    [](const ::testing::TestParamInfo<BadCase>& info) { return std::string(info.param.name); });

// An axis of huge components is a direction like any other: normalised without overflow.
TEST(UrdfLoader, HugeAxisComponentsGiveTheirDirection) {
  ModelBuilder b;
  add_urdf_string(b, robot(link("a") + link("b") + "<joint name=\"j\" type=\"continuous\"><parent link=\"a\"/><child link=\"b\"/><axis xyz=\"1e308 1e308 0\"/></joint>\n"), "axis.urdf", ".");
  const Model m = b.compile();
  const int j = m.joint_id("j");
  ASSERT_GE(j, 0);
  EXPECT_NEAR(m.jnt_axis[j][0], std::sqrt(0.5), 1e-15);
  EXPECT_NEAR(m.jnt_axis[j][1], std::sqrt(0.5), 1e-15);
  EXPECT_EQ(m.jnt_axis[j][2], 0.0);
}

// A package:// mesh of a URDF given without a folder (base "") is looked for from the working
// directory up, and a miss is the loader's own error, not a file system exception.
TEST(UrdfLoader, PackageMeshWithoutAFolderIsLookedForFromHere) {
  ModelBuilder b;
  try {
    add_urdf_string(b, robot("<link name=\"a\">" + kInertial + "<collision><geometry><mesh filename=\"package://p/no/such.obj\"/></geometry></collision></link>\n"), "here.urdf", "");
    FAIL() << "no error";
  } catch (const UrdfError& e) {
    EXPECT_NE(std::string(e.what()).find("not found"), std::string::npos) << e.what();
  }
}

// OBJ indices are whole integers; a collision mesh is a closed surface within the size limits.
TEST(MeshLoader, BadObjIndicesOpenSurfacesAndHugeMeshesAreRefused) {
  const std::string tetra_vertices = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n";
  auto refused = [](const std::string& obj, const std::string& expect) {
    try {
      const MeshData mesh = parse_mesh(obj, "bad.obj", {1, 1, 1});
      validate_convex_mesh("bad.obj", mesh);
      ADD_FAILURE() << "accepted; expected '" << expect << "'";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(expect), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("bad.obj"), std::string::npos) << e.what();
    }
  };
  refused(tetra_vertices + "f 1abc 2 3\n", "face corner '1abc' does not start with a vertex index");
  refused(tetra_vertices + "f 1 2 36893488147419103232\n", "does not start with a vertex index");
  refused(tetra_vertices + "f 1 3 2\nf 1 2 4\nf 1 4 3\n", "is on 1 triangle(s), not 2");  // one face missing
  refused(tetra_vertices + "v 0.1 0.1 0.1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n", "vertex 4 is on no face");
  std::string big;
  for (int i = 0; i <= kMaxMeshVertices; ++i) big += "v " + std::to_string(i) + " 0 0\n";
  refused(big, "more than 4096 vertices");
  MeshData many;  // built in memory: the engine's own check, before its vertices x faces work
  many.file = "bad.obj";
  many.vertices.assign(kMaxMeshVertices + 1, Vec3d{0, 0, 0});
  many.faces.push_back({0, 1, 2});
  try {
    validate_convex_mesh("bad.obj", many);
    ADD_FAILURE() << "accepted a mesh over the vertex limit";
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("at most 4096"), std::string::npos) << e.what();
  }
  // the closed tetrahedron passes
  EXPECT_NO_THROW(validate_convex_mesh("tetra.obj", parse_mesh(tetra_vertices + "f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n", "tetra.obj", {1, 1, 1})));
}

// Absurd sizes are refused with a message, before a model is built: deep nesting (which a
// recursive parser would overflow the stack on) and more links than a robot has.
TEST(UrdfLoader, AbsurdSizesAreRefusedBeforeBuilding) {
  auto refused = [](const std::string& xml, const std::string& expect) {
    ModelBuilder b;
    try {
      add_urdf_string(b, xml, "huge.urdf", ".");
      ADD_FAILURE() << "accepted; expected '" << expect << "'";
    } catch (const UrdfError& e) {
      EXPECT_NE(std::string(e.what()).find(expect), std::string::npos) << e.what();
    }
  };
  std::string deep;
  for (int i = 0; i < 100000; ++i) deep += "<a>";
  refused("<robot name=\"r\">" + deep, "malformed XML");
  std::string links;
  for (int i = 0; i < 2000; ++i) links += link("l" + std::to_string(i));
  refused(robot(links), "more than 1024 links");
}

TEST(UrdfLoader, MissingFileIsAnError) {
  EXPECT_THROW(load_urdf("/nonexistent/robot.urdf"), UrdfError);
}

// A device, a FIFO or a directory given as a model or mesh is refused at once, never read until
// memory runs out (/dev/zero) or forever (a FIFO with no writer).
TEST(UrdfLoader, FilesThatAreNotRegularAreRefused) {
  const std::string fifo = ::testing::TempDir() + "safehands_fifo_" + std::to_string(::getpid());
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  for (const std::string& path : {std::string("/dev/zero"), fifo, ::testing::TempDir()}) {
    try {
      load_urdf(path);
      ADD_FAILURE() << path << " was accepted as a URDF";
    } catch (const UrdfError& e) {
      EXPECT_NE(std::string(e.what()).find("not a regular file"), std::string::npos) << e.what();
    }
    try {
      load_mesh(path, Vec3d{1, 1, 1});
      ADD_FAILURE() << path << " was accepted as a mesh";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("not a regular file"), std::string::npos) << e.what();
    }
  }
  std::remove(fifo.c_str());
}

}  // namespace
}  // namespace safehands
