#include "robots/urdf_loader.hpp"

#include "common/archive.hpp"

#include <console_bridge/console.h>
#include <tinyxml2.h>
#include <urdf_parser/urdf_parser.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "robots/mesh_loader.hpp"

namespace safehands {

namespace {

namespace fs = std::filesystem;
using tinyxml2::XMLElement;

constexpr const char* kExt = "safehands:";

// Collects urdfdom's console_bridge messages so they can become one error.
class CapturedLog : public console_bridge::OutputHandler {
 public:
  CapturedLog() { console_bridge::useOutputHandler(this); }
  ~CapturedLog() override { console_bridge::restorePreviousOutputHandler(); }
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) messages_ += (messages_.empty() ? "" : "; ") + text;
  }
  const std::string& messages() const { return messages_; }

 private:
  std::string messages_;
};

bool is_extension(const XMLElement* e) { return std::string(e->Name()).rfind(kExt, 0) == 0; }

// Where each extension element may appear, and the attributes it takes.
const std::map<std::string, std::set<std::string>> kExtensionParents = {
    {"safehands:actuator", {"robot"}},     {"safehands:coupling", {"robot"}},
    {"safehands:contact_pair", {"robot"}}, {"safehands:contact_exclude", {"robot"}},
    {"safehands:capsule", {"link"}},       {"safehands:ellipsoid", {"link"}},
    {"safehands:armature", {"joint"}}};
const std::map<std::string, std::set<std::string>> kExtensionAttributes = {
    {"safehands:actuator", {"name", "joint", "kp", "kd", "effort", "ctrl_lower", "ctrl_upper"}},
    {"safehands:coupling", {"follower", "leader", "follower_coef", "leader_coef", "lower", "upper"}},
    {"safehands:contact_pair", {"geom1", "geom2", "friction"}},
    {"safehands:contact_exclude", {"body1", "body2"}},
    {"safehands:capsule", {"radius", "length", "xyz", "rpy", "name", "tag", "friction", "contype", "conaffinity"}},
    {"safehands:ellipsoid", {"radii", "xyz", "rpy", "name", "tag", "friction", "contype", "conaffinity"}},
    {"safehands:armature", {"value"}}};
// safehands: attributes on standard URDF elements
const std::map<std::string, std::set<std::string>> kExtensionAttributesOn = {
    {"collision", {"safehands:tag", "safehands:friction", "safehands:contype", "safehands:conaffinity"}}};

// Sizes past which a file is refused before its model is built (a Shadow Hand has 25 links).
constexpr size_t kMaxUrdfLinks = 1024;
constexpr size_t kMaxUrdfElements = 1 << 16;

class Loader {
 public:
  Loader(ModelBuilder& builder, std::string source, std::string base_dir, const UrdfOptions& opt)
      : b_(builder), source_(std::move(source)), base_dir_(std::move(base_dir)), opt_(opt) {}

  int load(const std::string& xml) {
    parse_xml(xml);
    validate();
    parse_urdfdom(xml);
    return build();
  }

 private:
  // ---- errors and attribute parsing ----
  [[noreturn]] void fail(const XMLElement* e, const std::string& what) const {
    throw UrdfError(source_ + ":" + std::to_string(e ? e->GetLineNum() : 0) + ": " + what);
  }
  std::string attr(const XMLElement* e, const char* name, const std::string& what) const {
    const char* v = e->Attribute(name);
    if (!v) fail(e, what + ": <" + e->Name() + "> lacks attribute '" + name + "'");
    return v;
  }
  std::vector<double> numbers(const XMLElement* e, const char* name, size_t n, const std::string& what,
                              std::vector<double> fallback) const {
    const char* v = e->Attribute(name);
    if (!v) {
      if (fallback.empty()) fail(e, what + ": <" + e->Name() + "> lacks attribute '" + name + "'");
      return fallback;
    }
    std::istringstream in(v);
    std::vector<double> out;
    double x;
    while (in >> x) out.push_back(x);
    in.clear();
    std::string rest;
    in >> rest;
    if (out.size() != n || !rest.empty())
      fail(e, what + ": attribute " + name + "=\"" + v + "\" must hold " + std::to_string(n) + " number(s)");
    for (double y : out)
      if (!std::isfinite(y)) fail(e, what + ": attribute " + name + " is not finite");
    return out;
  }
  double number(const XMLElement* e, const char* name, const std::string& what, double fallback = NAN,
                bool required = false) const {
    if (!e->Attribute(name) && !required) return fallback;
    return numbers(e, name, 1, what, {})[0];
  }
  Quatd rpy_quat(const XMLElement* origin, const std::string& what) const {
    if (!origin) return {1, 0, 0, 0};
    const auto r = numbers(origin, "rpy", 3, what, {0, 0, 0});
    return rpy_to_quat(r[0], r[1], r[2]);
  }
  Vec3d xyz(const XMLElement* origin, const std::string& what) const {
    if (!origin) return {0, 0, 0};
    const auto p = numbers(origin, "xyz", 3, what, {0, 0, 0});
    return {p[0], p[1], p[2]};
  }

  // ---- stage 1: XML ----
  void parse_xml(const std::string& xml) {
    if (doc_.Parse(xml.c_str(), xml.size()) != tinyxml2::XML_SUCCESS)
      throw UrdfError(source_ + ":" + std::to_string(doc_.ErrorLineNum()) + ": malformed XML: " +
                      doc_.ErrorStr());
    robot_ = doc_.RootElement();
    if (!robot_ || std::string(robot_->Name()) != "robot")
      fail(robot_, "the root element must be <robot>");
  }

  // ---- stage 2: our own checks, with line numbers ----
  // Every safehands: element where it belongs with known attributes, every safehands: attribute
  // on an element that takes it; and the document within its size limits.
  void validate_extensions() {
    size_t elements = 0;
    std::vector<const XMLElement*> stack{robot_};
    while (!stack.empty()) {
      const XMLElement* e = stack.back();
      stack.pop_back();
      if (++elements > kMaxUrdfElements)
        fail(e, "more than " + std::to_string(kMaxUrdfElements) + " XML elements: not a robot description");
      const std::string tag = e->Name();
      // urdfdom hands some parse errors, which quote the attribute's text, to printf as the
      // format: a '%' there reads or writes memory (a crash found by tests/fuzz/urdf_fuzz.cpp)
      for (const tinyxml2::XMLAttribute* a = e->FirstAttribute(); a; a = a->Next())
        if (std::strchr(a->Value(), '%'))
          fail(e, "<" + tag + "> attribute '" + a->Name() + "' contains '%', which a URDF read through urdfdom may not "
                  "hold (urdfdom passes parse errors that quote it to printf as the format)");
      if (is_extension(e)) {
        const auto parents = kExtensionParents.find(tag);
        if (parents == kExtensionParents.end()) fail(e, "unknown extension element <" + tag + ">");
        const std::string parent = e->Parent()->ToElement() ? e->Parent()->ToElement()->Name() : "";
        if (!parents->second.count(parent))
          fail(e, "<" + tag + "> belongs in <" + *parents->second.begin() + ">, not in <" + parent + ">");
        if (e->FirstChildElement()) fail(e, "<" + tag + "> takes no child elements");
        const std::set<std::string>& known = kExtensionAttributes.at(tag);
        for (const tinyxml2::XMLAttribute* a = e->FirstAttribute(); a; a = a->Next())
          if (!known.count(a->Name())) fail(e, "<" + tag + "> has no attribute '" + a->Name() + "'");
      } else {
        const auto on = kExtensionAttributesOn.find(tag);
        for (const tinyxml2::XMLAttribute* a = e->FirstAttribute(); a; a = a->Next())
          if (std::string(a->Name()).rfind(kExt, 0) == 0 && (on == kExtensionAttributesOn.end() || !on->second.count(a->Name())))
            fail(e, "<" + tag + "> has no attribute '" + a->Name() + "'");
      }
      for (const XMLElement* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) stack.push_back(c);
    }
  }

  std::string name_of(const XMLElement* e, const std::string& what) const {
    const std::string name = attr(e, "name", what);
    if (name.empty()) fail(e, what + ": empty name");
    return name;
  }

  void validate() {
    validate_extensions();
    for (const XMLElement* e = robot_->FirstChildElement(); e; e = e->NextSiblingElement()) {
      const std::string tag = e->Name();
      if (tag == "link") {
        const std::string name = name_of(e, "link");
        if (links_.count(name)) fail(e, "duplicate link '" + name + "'");
        if (links_.size() == kMaxUrdfLinks) fail(e, "more than " + std::to_string(kMaxUrdfLinks) + " links");
        links_[name] = e;
        link_order_.push_back(name);
        validate_link(e, name);
      } else if (tag == "joint") {
        const std::string name = name_of(e, "joint");
        if (joint_el_.count(name)) fail(e, "duplicate joint '" + name + "'");
        joint_el_[name] = e;
        joint_order_.push_back(name);
      }
    }
    if (links_.empty()) fail(robot_, "robot has no links");
    std::map<std::string, std::string> parent_joint_of;  // child link -> joint
    for (const std::string& jn : joint_order_) {
      const XMLElement* e = joint_el_[jn];
      validate_joint(e, jn);
      const std::string child = attr(e->FirstChildElement("child"), "link", "joint '" + jn + "'");
      if (parent_joint_of.count(child))
        fail(e, "link '" + child + "' has two parent joints, '" + parent_joint_of[child] + "' and '" + jn + "'");
      parent_joint_of[child] = jn;
    }
    std::vector<std::string> roots;
    for (const std::string& ln : link_order_)
      if (!parent_joint_of.count(ln)) roots.push_back(ln);
    if (roots.empty()) fail(robot_, "the joints form a cycle: every link has a parent");
    if (roots.size() > 1) {
      std::string list;
      for (const auto& r : roots) list += (list.empty() ? "'" : ", '") + r + "'";
      fail(links_[roots[1]], "links must form one tree, found " + std::to_string(roots.size()) + " roots: " + list);
    }
    root_ = roots[0];
    // children in file order; every link must be reachable from the root (else a cycle)
    for (const std::string& jn : joint_order_) {
      const XMLElement* e = joint_el_[jn];
      children_[e->FirstChildElement("parent")->Attribute("link")].push_back(jn);
    }
    std::set<std::string> seen{root_};
    std::vector<std::string> stack{root_};
    while (!stack.empty()) {
      const std::string l = stack.back();
      stack.pop_back();
      for (const std::string& jn : children_[l]) {
        const std::string c = joint_el_[jn]->FirstChildElement("child")->Attribute("link");
        if (seen.insert(c).second) stack.push_back(c);
      }
    }
    for (const std::string& ln : link_order_)
      if (!seen.count(ln)) fail(joint_el_[parent_joint_of[ln]], "the joints form a cycle through link '" + ln + "'");
  }

  void validate_link(const XMLElement* e, const std::string& name) {
    const std::string where = "link '" + name + "'";
    if (const XMLElement* in = e->FirstChildElement("inertial")) {
      const XMLElement* mass = in->FirstChildElement("mass");
      if (!mass) fail(in, where + ": <inertial> lacks <mass>");
      const double mv = number(mass, "value", where, NAN, true);
      if (!(mv > 0)) fail(mass, where + ": mass must be positive, got " + std::to_string(mv));
      const XMLElement* I = in->FirstChildElement("inertia");
      if (!I) fail(in, where + ": <inertial> lacks <inertia>");
      std::array<double, 6> inertia;
      const char* names[6] = {"ixx", "iyy", "izz", "ixy", "ixz", "iyz"};
      for (int k = 0; k < 6; ++k) inertia[k] = number(I, names[k], where, NAN, true);
      const XMLElement* origin = in->FirstChildElement("origin");
      xyz(origin, where + " inertial origin");  // refuses what is not 3 finite numbers
      rpy_quat(origin, where + " inertial origin");
      try {
        validate_mass_properties(where, mv, inertia);
      } catch (const ModelError& err) {
        fail(I, err.what());
      }
    }
    for (const XMLElement* c = e->FirstChildElement("collision"); c; c = c->NextSiblingElement("collision")) {
      const XMLElement* g = c->FirstChildElement("geometry");
      const XMLElement* shape = g ? g->FirstChildElement() : nullptr;
      if (!shape) fail(c, where + ": <collision> without a shape in <geometry>");
      if (std::string(shape->Name()) == "mesh") resolve_mesh(shape, where);
    }
  }

  std::string resolve_mesh(const XMLElement* mesh, const std::string& where) const {
    std::string file = attr(mesh, "filename", where + " mesh");
    if (file.empty()) fail(mesh, where + ": empty mesh filename");
    std::vector<fs::path> candidates;
    if (file.rfind("file://", 0) == 0) file = file.substr(7);
    const fs::path base = base_dir_.empty() ? fs::path(".") : fs::path(base_dir_);
    if (file.rfind("package://", 0) == 0) {
      // package://pkg/rest: look for rest beside the URDF and in its parents
      const size_t slash = file.find('/', 10);
      if (slash == std::string::npos || slash + 1 == file.size())
        fail(mesh, where + ": mesh '" + file + "' names a package but no file in it (package://pkg/path)");
      const std::string rest = file.substr(slash + 1);
      std::error_code ec;
      fs::path dir = fs::absolute(base, ec);
      if (ec) fail(mesh, where + ": cannot resolve the URDF's folder '" + base.string() + "': " + ec.message());
      for (;; dir = dir.parent_path()) {
        candidates.push_back(dir / rest);
        if (dir == dir.parent_path()) break;
      }
    } else {
      candidates.push_back(fs::path(file).is_absolute() ? fs::path(file) : base / file);
    }
    for (const fs::path& p : candidates) {
      std::error_code ec;  // a name too long for the file system is a file that is not there
      if (fs::is_regular_file(p, ec)) return p.string();
    }
    fail(mesh, where + ": mesh file '" + file + "' not found (looked at " + candidates.front().string() + ")");
  }

  void validate_joint(const XMLElement* e, const std::string& name) {
    const std::string where = "joint '" + name + "'";
    const std::string type = attr(e, "type", where);
    static const std::set<std::string> kTypes{"revolute", "continuous", "prismatic", "fixed", "floating", "planar"};
    if (!kTypes.count(type)) fail(e, where + ": unknown joint type '" + type + "'");
    for (const char* side : {"parent", "child"}) {
      const XMLElement* s = e->FirstChildElement(side);
      if (!s) fail(e, where + ": missing <" + side + ">");
      const std::string l = attr(s, "link", where);
      if (!links_.count(l)) fail(s, where + ": " + side + " link '" + l + "' does not exist");
    }
    if (const XMLElement* axis = e->FirstChildElement("axis")) {
      const auto a = numbers(axis, "xyz", 3, where + " axis", {});
      if (type != "fixed" && type != "floating" && !(std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]) > 1e-9))
        fail(axis, where + ": zero axis");
    }
    const XMLElement* limit = e->FirstChildElement("limit");
    if ((type == "revolute" || type == "prismatic") && !limit)
      fail(e, where + ": a " + type + " joint requires <limit>");
    if (limit) {
      const double lo = number(limit, "lower", where, 0), hi = number(limit, "upper", where, 0);
      if (lo > hi) fail(limit, where + ": limit lower " + std::to_string(lo) + " > upper " + std::to_string(hi));
      if (number(limit, "effort", where, 0) < 0) fail(limit, where + ": negative effort limit");
    }
    const XMLElement* origin = e->FirstChildElement("origin");
    xyz(origin, where + " origin");  // refuses what is not 3 finite numbers
    rpy_quat(origin, where + " origin");
  }

  // ---- stage 3: urdfdom ----
  void parse_urdfdom(const std::string& xml) {
    CapturedLog log;
    urdf_ = urdf::parseURDF(xml);
    if (!urdf_) throw UrdfError(source_ + ": urdfdom rejected the file: " + log.messages());
    // urdfdom reads the text with its own XML parser; where the two decode a name differently
    // (a stray '&', say), the tree we checked is not the one urdfdom built
    for (const auto& [name, e] : links_) {
      const urdf::LinkConstSharedPtr l = urdf_->getLink(name);
      if (!l || bool(l->parent_joint) != (name != root_))
        fail(e, "link '" + name + "' reads differently through urdfdom (an XML entity or character it decodes otherwise)");
    }
    for (const auto& [name, e] : joint_el_) {
      const urdf::JointConstSharedPtr j = urdf_->getJoint(name);
      if (!j || j->child_link_name != e->FirstChildElement("child")->Attribute("link") ||
          j->parent_link_name != e->FirstChildElement("parent")->Attribute("link"))
        fail(e, "joint '" + name + "' reads differently through urdfdom (an XML entity or character it decodes otherwise)");
    }
  }

  // ---- stage 4: bodies, geoms, actuators, couplings ----
  int build() {
    const std::string& P = opt_.prefix;
    const bool root_is_world = root_ == "world";
    int root_body = 0;
    if (root_is_world) {
      body_of_[root_] = 0;
    } else {
      BodySpec root = body_spec(root_);
      root.parent = 0;
      root.pos = opt_.base_pos;
      root.quat = opt_.base_quat;
      if (opt_.floating_base) {
        root.joint.type = JointType::kFree;
        root.joint.name = P + root_ + "_free";
      }
      b_.begin_articulation(P + root_);
      try {
        root_body = body_of_[root_] = b_.add_body(root);
      } catch (const ModelError& err) {
        fail(links_.at(root_), err.what());
      }
      add_geoms(root_, root_body);
    }
    // depth-first, children in file order
    std::vector<std::string> stack;
    for (auto it = children_[root_].rbegin(); it != children_[root_].rend(); ++it) stack.push_back(*it);
    while (!stack.empty()) {
      const std::string jn = stack.back();
      stack.pop_back();
      const int body = add_joint_body(jn, root_is_world);
      if (root_body == 0) root_body = body;
      const std::string child = urdf_->getJoint(jn)->child_link_name;
      for (auto it = children_[child].rbegin(); it != children_[child].rend(); ++it) stack.push_back(*it);
    }
    add_actuators_and_couplings();
    add_contact_filters();
    return root_body;
  }

  BodySpec body_spec(const std::string& link) const {
    BodySpec s;
    s.name = opt_.prefix + link;
    s.gravity = opt_.gravity;
    s.linear_damping = opt_.linear_damping;
    s.angular_damping = opt_.angular_damping;
    const urdf::LinkConstSharedPtr l = urdf_->getLink(link);
    if (l->inertial) {
      const urdf::Inertial& in = *l->inertial;
      s.mass = in.mass;
      s.com = {in.origin.position.x, in.origin.position.y, in.origin.position.z};
      // inertia given in the inertial frame: I_B = R I R^T
      const auto R = quat_to_matrix({in.origin.rotation.w, in.origin.rotation.x, in.origin.rotation.y, in.origin.rotation.z});
      const double I[9] = {in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz};
      double RI[9], out[9];
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) RI[3 * i + j] = R[3 * i] * I[j] + R[3 * i + 1] * I[3 + j] + R[3 * i + 2] * I[6 + j];
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) out[3 * i + j] = RI[3 * i] * R[3 * j] + RI[3 * i + 1] * R[3 * j + 1] + RI[3 * i + 2] * R[3 * j + 2];
      s.inertia = {out[0], out[4], out[8], out[1], out[2], out[5]};
    }
    return s;
  }

  int add_joint_body(const std::string& jn, bool root_is_world) {
    const urdf::JointConstSharedPtr j = urdf_->getJoint(jn);
    const XMLElement* je = joint_el_.at(jn);
    const std::string where = "joint '" + jn + "'";
    BodySpec s = body_spec(j->child_link_name);
    s.parent = body_of_.at(j->parent_link_name);
    const auto& o = j->parent_to_joint_origin_transform;
    s.pos = {o.position.x, o.position.y, o.position.z};
    s.quat = {o.rotation.w, o.rotation.x, o.rotation.y, o.rotation.z};
    if (s.parent == 0 && root_is_world) {
      // children of a "world" root: place them with the base pose
      const auto R = quat_to_matrix(opt_.base_quat);
      s.pos = {opt_.base_pos[0] + R[0] * s.pos[0] + R[1] * s.pos[1] + R[2] * s.pos[2],
               opt_.base_pos[1] + R[3] * s.pos[0] + R[4] * s.pos[1] + R[5] * s.pos[2],
               opt_.base_pos[2] + R[6] * s.pos[0] + R[7] * s.pos[1] + R[8] * s.pos[2]};
      s.quat = quat_multiply(opt_.base_quat, s.quat);
      b_.begin_articulation(s.name);
    }
    JointSpec& js = s.joint;
    js.name = opt_.prefix + jn;
    js.axis = {j->axis.x, j->axis.y, j->axis.z};
    if (j->dynamics) {
      js.damping = j->dynamics->damping;
      js.friction = j->dynamics->friction;
    }
    if (j->limits) {
      js.effort_limit = j->limits->effort > 0 ? j->limits->effort : kInf;
      js.velocity_limit = j->limits->velocity > 0 ? j->limits->velocity : kInf;
    }
    if (const XMLElement* arm = je->FirstChildElement("safehands:armature")) {
      js.armature = number(arm, "value", where + " armature", NAN, true);
      if (js.armature < 0) fail(arm, where + ": negative armature");
    }
    switch (j->type) {
      case urdf::Joint::REVOLUTE:
      case urdf::Joint::PRISMATIC:
        js.type = j->type == urdf::Joint::REVOLUTE ? JointType::kRevolute : JointType::kPrismatic;
        js.limited = true;
        js.lower = j->limits->lower;
        js.upper = j->limits->upper;
        break;
      case urdf::Joint::CONTINUOUS: js.type = JointType::kContinuous; break;
      case urdf::Joint::FIXED: js.type = JointType::kFixed; break;
      case urdf::Joint::FLOATING:
        if (s.parent != 0) fail(je, where + ": a floating joint must attach its child to the world");
        js.type = JointType::kFree;
        break;
      case urdf::Joint::PLANAR:
        return add_planar(s, where, je);
      default: fail(je, where + ": unsupported joint type");
    }
    int body;
    try {
      body = b_.add_body(s);
    } catch (const ModelError& err) {
      fail(je, err.what());
    }
    body_of_[j->child_link_name] = body;
    add_geoms(j->child_link_name, body);
    if (j->mimic) {
      CouplingSpec c;
      c.follower = js.name;
      c.leader = opt_.prefix + j->mimic->joint_name;
      c.follower_coef = 1;
      c.leader_coef = -j->mimic->multiplier;
      c.lower = c.upper = j->mimic->offset;
      mimics_.push_back({je, c});
    }
    return body;
  }

  // A planar joint moves in the plane normal to its axis: two prismatic DoFs along in-plane axes
  // through massless frames, then a revolute DoF about the normal on the child.
  int add_planar(BodySpec child, const std::string& where, const XMLElement* je) {
    const Vec3d n = child.joint.axis;
    const double nn = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    const Vec3d z{n[0] / nn, n[1] / nn, n[2] / nn};
    const Vec3d helper = std::abs(z[0]) < 0.9 ? Vec3d{1, 0, 0} : Vec3d{0, 1, 0};
    Vec3d x{helper[1] * z[2] - helper[2] * z[1], helper[2] * z[0] - helper[0] * z[2], helper[0] * z[1] - helper[1] * z[0]};
    const double xn = std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
    x = {x[0] / xn, x[1] / xn, x[2] / xn};
    const Vec3d y{z[1] * x[2] - z[2] * x[1], z[2] * x[0] - z[0] * x[2], z[0] * x[1] - z[1] * x[0]};
    try {
      int parent = child.parent;
      for (int k = 0; k < 2; ++k) {
        BodySpec slide;
        slide.name = child.name + (k == 0 ? "_planar_x" : "_planar_y");
        slide.parent = parent;
        slide.pos = k == 0 ? child.pos : Vec3d{0, 0, 0};
        slide.quat = k == 0 ? child.quat : Quatd{1, 0, 0, 0};
        slide.gravity = child.gravity;
        slide.joint.name = child.joint.name + (k == 0 ? "_x" : "_y");
        slide.joint.type = JointType::kPrismatic;
        slide.joint.axis = k == 0 ? x : y;
        slide.joint.damping = child.joint.damping;
        parent = b_.add_body(slide);
      }
      child.parent = parent;
      child.pos = {0, 0, 0};
      child.quat = {1, 0, 0, 0};
      child.joint.type = JointType::kContinuous;
      child.joint.axis = z;
      const int body = b_.add_body(child);
      body_of_[child.name.substr(opt_.prefix.size())] = body;
      add_geoms(child.name.substr(opt_.prefix.size()), body);
      return body;
    } catch (const ModelError& err) {
      fail(je, where + ": " + err.what());
    }
  }

  void add_geoms(const std::string& link, int body) {
    const XMLElement* le = links_.at(link);
    const std::string where = "link '" + link + "'";
    int k = 0;
    for (const XMLElement* c = le->FirstChildElement(); c; c = c->NextSiblingElement()) {
      const std::string tag = c->Name();
      GeomSpec g;
      g.body = body;
      const XMLElement* origin = c->FirstChildElement("origin");
      if (tag == "collision") {
        g.name = opt_.prefix + (c->Attribute("name") ? c->Attribute("name") : link + "_collision" + std::to_string(k));
        if (const char* t = c->Attribute("safehands:tag")) g.tag = t;
        contact_attributes(c, "safehands:", where, g);
        const XMLElement* shape = c->FirstChildElement("geometry")->FirstChildElement();
        const std::string type = shape->Name();
        const std::string what = where + " collision " + type;
        if (type == "box") {
          const auto sz = numbers(shape, "size", 3, what, {});
          g.type = GeomType::kBox;
          g.size = {sz[0] / 2, sz[1] / 2, sz[2] / 2};
        } else if (type == "sphere") {
          g.type = GeomType::kSphere;
          g.size = {number(shape, "radius", what, NAN, true), 0, 0};
        } else if (type == "cylinder") {
          g.type = GeomType::kCylinder;
          g.size = {number(shape, "radius", what, NAN, true), number(shape, "length", what, NAN, true) / 2, 0};
        } else if (type == "mesh") {
          const auto sc = numbers(shape, "scale", 3, what, {1, 1, 1});
          const std::string path = resolve_mesh(shape, where);
          try {
            g.mesh = b_.add_mesh(load_mesh(path, {sc[0], sc[1], sc[2]}));
          } catch (const std::runtime_error& err) {
            fail(shape, where + ": " + err.what());
          }
          g.type = GeomType::kMesh;
          g.size = {sc[0], sc[1], sc[2]};
        } else {
          fail(shape, where + ": unknown geometry <" + type + "> (use <safehands:capsule> for capsules)");
        }
        ++k;
      } else if (tag == "safehands:capsule" || tag == "safehands:ellipsoid") {
        origin = c;  // xyz and rpy sit on the element itself
        g.name = opt_.prefix + (c->Attribute("name") ? c->Attribute("name") : link + "_" + tag.substr(10) + std::to_string(k++));
        if (const char* t = c->Attribute("tag")) g.tag = t;
        contact_attributes(c, "", where, g);
        if (tag == "safehands:capsule") {
          g.type = GeomType::kCapsule;
          g.size = {number(c, "radius", where + " capsule", NAN, true), number(c, "length", where + " capsule", NAN, true) / 2, 0};
        } else {
          const auto r = numbers(c, "radii", 3, where + " ellipsoid", {});
          g.type = GeomType::kEllipsoid;
          g.size = {r[0], r[1], r[2]};
        }
      } else {
        continue;
      }
      g.pos = xyz(origin, where);
      g.quat = rpy_quat(origin, where);
      try {
        b_.add_geom(g);
      } catch (const ModelError& err) {
        fail(c, where + ": " + err.what());
      }
      if (!geom_names_.insert(g.name).second) fail(c, where + ": duplicate collision name '" + g.name + "'");
    }
  }

  // friction, contype, conaffinity of a collision shape (prefixed "safehands:" on <collision>)
  void contact_attributes(const XMLElement* e, const std::string& ns, const std::string& where, GeomSpec& g) {
    g.friction = number(e, (ns + "friction").c_str(), where, g.friction);
    for (auto [name, field] : {std::pair{"contype", &g.contype}, std::pair{"conaffinity", &g.conaffinity}}) {
      const double v = number(e, (ns + name).c_str(), where, *field);
      if (!(v >= 0 && v <= 4294967295.0 && v == std::floor(v)))
        fail(e, where + ": " + ns + name + " must be a non-negative integer bit mask");
      *field = static_cast<unsigned>(v);
    }
  }

  // <safehands:contact_pair geom1 geom2/> and <safehands:contact_exclude body1 body2/>
  void add_contact_filters() {
    const std::string& P = opt_.prefix;
    for (const XMLElement* e = robot_->FirstChildElement(); e; e = e->NextSiblingElement()) {
      const std::string tag = e->Name();
      if (tag == "safehands:contact_pair") {
        const std::string a = P + attr(e, "geom1", "contact pair"), b = P + attr(e, "geom2", "contact pair");
        for (const std::string& g : {a, b})
          if (!geom_names_.count(g)) fail(e, "contact pair: unknown collision geom '" + g + "'");
        const double friction = number(e, "friction", "contact pair", -1);
        if (e->Attribute("friction") && !(friction >= 0)) fail(e, "contact pair: friction must be >= 0");
        b_.add_contact_pair(a, b, friction);
      } else if (tag == "safehands:contact_exclude") {
        const std::string a = attr(e, "body1", "contact exclude"), b = attr(e, "body2", "contact exclude");
        for (const std::string& l : {a, b})
          if (!links_.count(l)) fail(e, "contact exclude: unknown link '" + l + "'");
        b_.add_contact_exclude(P + a, P + b);
      }
    }
  }

  static bool one_dof(const urdf::Joint& j) {
    return j.type == urdf::Joint::REVOLUTE || j.type == urdf::Joint::CONTINUOUS || j.type == urdf::Joint::PRISMATIC;
  }

  void add_actuators_and_couplings() {
    const std::string& P = opt_.prefix;
    for (const XMLElement* e = robot_->FirstChildElement("safehands:actuator"); e;
         e = e->NextSiblingElement("safehands:actuator")) {
      ActuatorSpec a;
      const std::string joint = attr(e, "joint", "actuator");
      a.name = P + (e->Attribute("name") ? e->Attribute("name") : joint);
      a.joint = P + joint;
      const std::string where = "actuator '" + a.name + "'";
      const urdf::JointConstSharedPtr j = urdf_->getJoint(joint);
      if (!j) fail(e, where + ": unknown joint '" + joint + "'");
      if (!one_dof(*j)) fail(e, where + ": joint '" + joint + "' is not 1-DoF (revolute, continuous or prismatic)");
      a.kp = number(e, "kp", where, NAN, true);
      a.kd = number(e, "kd", where, NAN, true);
      const double joint_effort = j->limits && j->limits->effort > 0 ? j->limits->effort : kInf;
      a.effort_limit = number(e, "effort", where, joint_effort);
      const bool limited = j->type == urdf::Joint::REVOLUTE || j->type == urdf::Joint::PRISMATIC;
      a.ctrl_lower = number(e, "ctrl_lower", where, limited ? j->limits->lower : -kInf);
      a.ctrl_upper = number(e, "ctrl_upper", where, limited ? j->limits->upper : kInf);
      try {
        b_.add_actuator(a);
      } catch (const ModelError& err) {
        fail(e, err.what());
      }
    }
    for (const XMLElement* e = robot_->FirstChildElement("safehands:coupling"); e;
         e = e->NextSiblingElement("safehands:coupling")) {
      CouplingSpec c;
      c.follower = P + attr(e, "follower", "coupling");
      c.leader = P + attr(e, "leader", "coupling");
      const std::string where = "coupling of '" + c.follower + "'";
      c.follower_coef = number(e, "follower_coef", where, NAN, true);
      c.leader_coef = number(e, "leader_coef", where, NAN, true);
      c.lower = number(e, "lower", where, NAN, true);
      c.upper = number(e, "upper", where, NAN, true);
      mimics_.push_back({e, c});
    }
    for (const auto& [e, c] : mimics_) {
      for (const std::string& j : {c.follower, c.leader})
        if (!joint_el_.count(j.substr(P.size())))
          fail(e, "coupling of '" + c.follower + "': unknown joint '" + j + "'");
        else if (!one_dof(*urdf_->getJoint(j.substr(P.size()))))
          fail(e, "coupling of '" + c.follower + "': joint '" + j + "' is not 1-DoF (revolute, continuous or prismatic)");
      try {
        b_.add_coupling(c);
      } catch (const ModelError& err) {
        fail(e, err.what());
      }
    }
  }

  ModelBuilder& b_;
  std::string source_, base_dir_;
  UrdfOptions opt_;
  tinyxml2::XMLDocument doc_;
  const XMLElement* robot_ = nullptr;
  std::map<std::string, const XMLElement*> links_, joint_el_;
  std::set<std::string> geom_names_;  // collision geoms added so far (prefixed)
  std::vector<std::string> link_order_, joint_order_;
  std::map<std::string, std::vector<std::string>> children_;  // link -> child joints, file order
  std::string root_;
  urdf::ModelInterfaceSharedPtr urdf_;
  std::map<std::string, int> body_of_;
  std::vector<std::pair<const XMLElement*, CouplingSpec>> mimics_;
};

}  // namespace

int add_urdf_string(ModelBuilder& builder, const std::string& xml, const std::string& source_name,
                    const std::string& base_dir, const UrdfOptions& options) {
  return Loader(builder, source_name, base_dir, options).load(xml);
}

int add_urdf_file(ModelBuilder& builder, const std::string& path, const UrdfOptions& options) {
  constexpr std::uintmax_t kMaxUrdfBytes = 64 << 20;
  std::string xml;
  try {
    xml = read_regular_file(path, kMaxUrdfBytes, "a URDF file");
  } catch (const std::runtime_error& e) {
    throw UrdfError(e.what());
  }
  return add_urdf_string(builder, xml, path, fs::path(path).parent_path().string(), options);
}

Model load_urdf(const std::string& path, const UrdfOptions& options) {
  ModelBuilder builder;
  add_urdf_file(builder, path, options);
  return builder.compile();
}

}  // namespace safehands
