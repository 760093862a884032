// genlfd::vision redundant-frame groups and localisation -> genlfd._genlfd.vision
#include "genlfd/errors.hpp"
#include "genlfd/groups.hpp"
#include "genlfd/localisation.hpp"

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <array>
#include <optional>

#include "common.hpp"

namespace genlfd::bindings {
using namespace genlfd::vision;

void bind_frame_groups(py::module_& root) {
  py::module_ m = root.def_submodule("vision", "image task parameters (genlfd::vision)");
  static const GroupOptions kGroup;
  py::dict group;
  group["max_distance_std_m"] = kGroup.max_distance_std_m;
  group["max_angle_std_deg"] = kGroup.max_angle_std_deg;
  group["eps_start"] = kGroup.eps_start;
  group["eps_step"] = kGroup.eps_step;
  group["eps_max"] = kGroup.eps_max;
  group["max_leads"] = kGroup.max_leads;
  m.attr("GROUP_DEFAULTS") = group;
  py::enum_<GroupRule>(m, "GroupRule").value("TOLERANCE", GroupRule::Tolerance).value("THESIS", GroupRule::Thesis);

  py::class_<PlanarPoses>(m, "PlanarPoses")
      .def(py::init([](Eigen::MatrixXd x, Eigen::MatrixXd y, Eigen::MatrixXd theta) {
             return PlanarPoses{std::move(x), std::move(y), std::move(theta)};
           }),
           py::arg("x"), py::arg("y"), py::arg("theta"))
      .def_readonly("x", &PlanarPoses::x)
      .def_readonly("y", &PlanarPoses::y)
      .def_readonly("theta", &PlanarPoses::theta);

  py::class_<FrameGroups>(m, "FrameGroups")
      .def_readonly("members", &FrameGroups::members)
      .def_readonly("leads", &FrameGroups::leads)
      .def_readonly("group_of", &FrameGroups::group_of)
      .def_readonly("offsets", &FrameGroups::offsets)
      .def_readonly("offset_spread_m", &FrameGroups::offset_spread_m)
      .def_readonly("heights_m", &FrameGroups::heights_m)
      .def_property_readonly("parallax",
                             [](const FrameGroups& g) {
                               return std::array<double, 3>{g.parallax.x, g.parallax.y, g.parallax.height};
                             })
      .def_readonly("rule", &FrameGroups::rule)
      .def_readonly("epsilon", &FrameGroups::epsilon)
      .def_readonly("truncated", &FrameGroups::truncated)
      .def_readonly("n_groups_found", &FrameGroups::n_groups_found)
      .def_property_readonly("n_groups", &FrameGroups::n_groups);

  m.def(
      "group_frames",
      [](const PlanarPoses& poses, const Eigen::VectorXd& responses, const std::string& rule, double max_distance_std_m,
         double max_angle_std_deg, double eps_start, double eps_step, double eps_max, int max_leads,
         std::optional<std::array<double, 3>> parallax) {
        GroupOptions o;
        if (rule == "tolerance")
          o.rule = GroupRule::Tolerance;
        else if (rule == "thesis")
          o.rule = GroupRule::Thesis;
        else
          throw InvalidInput("rule: expected \"tolerance\" or \"thesis\", got \"" + rule + "\"");
        o.max_distance_std_m = max_distance_std_m;
        o.max_angle_std_deg = max_angle_std_deg;
        o.eps_start = eps_start;
        o.eps_step = eps_step;
        o.eps_max = eps_max;
        o.max_leads = max_leads;
        if (parallax) o.parallax = Parallax{(*parallax)[0], (*parallax)[1], (*parallax)[2]};
        py::gil_scoped_release release;
        return group_frames(poses, responses, o);
      },
      // GroupOptions' own defaults (groups.hpp), written once.
      py::arg("poses"), py::arg("responses"), py::arg("rule") = "tolerance",
      py::arg("max_distance_std_m") = kGroup.max_distance_std_m, py::arg("max_angle_std_deg") = kGroup.max_angle_std_deg,
      py::arg("eps_start") = kGroup.eps_start, py::arg("eps_step") = kGroup.eps_step, py::arg("eps_max") = kGroup.eps_max,
      py::arg("max_leads") = kGroup.max_leads, py::arg("parallax") = py::none());
  m.def("relative_poses", &relative_poses, py::arg("poses"), py::arg("lead"), py::arg("member"));
  m.def("fitted_lead_poses", &fitted_lead_poses, py::arg("groups"), py::arg("poses"), py::arg("group"));

  py::class_<Localisation>(m, "Localisation")
      .def_readonly("groups", &Localisation::groups)
      .def_readonly("leads", &Localisation::leads)
      .def_readonly("poses", &Localisation::poses)
      .def_property_readonly("seen",
                             [](const Localisation& l) { return std::vector<bool>(l.seen.begin(), l.seen.end()); })
      .def_readonly("inliers", &Localisation::inliers)
      .def_readonly("scene_keypoints", &Localisation::scene_keypoints);

  static const LocaliserOptions kLoc;
  py::class_<Localiser>(m, "Localiser")
      .def(py::init([](const CandidateFrames& frames, const FrameGroups& groups, const PlanarPoses& demo_poses,
                       std::vector<int> group_ids, double ratio, int max_members_per_group, double inlier_distance_m,
                       double inlier_angle_deg, int min_inliers, bool use_flann, unsigned seed) {
             LocaliserOptions o;
             o.ratio = ratio;
             o.max_members_per_group = max_members_per_group;
             o.inlier_distance_m = inlier_distance_m;
             o.inlier_angle_deg = inlier_angle_deg;
             o.min_inliers = min_inliers;
             o.use_flann = use_flann;
             o.seed = seed;
             return Localiser(frames, groups, demo_poses, std::move(group_ids), o);
           }),
           // LocaliserOptions' own defaults (localisation.hpp), written once.
           py::arg("frames"), py::arg("groups"), py::arg("demo_poses"), py::arg("group_ids") = std::vector<int>{},
           py::arg("ratio") = kLoc.ratio, py::arg("max_members_per_group") = kLoc.max_members_per_group,
           py::arg("inlier_distance_m") = kLoc.inlier_distance_m, py::arg("inlier_angle_deg") = kLoc.inlier_angle_deg,
           py::arg("min_inliers") = kLoc.min_inliers, py::arg("use_flann") = kLoc.use_flann,
           py::arg("seed") = kLoc.seed)
      .def(
          "match",
          [](const Localiser& l, const Keypoints& scene) {
            py::gil_scoped_release release;
            return l.match(scene);
          },
          py::arg("scene"))
      .def("estimate", &Localiser::estimate, py::arg("matches"), py::arg("scene_world"))
      .def(
          "localise",
          [](const Localiser& l, const Keypoints& scene, const Eigen::MatrixX3d& world) {
            py::gil_scoped_release release;
            return l.localise(scene, world);
          },
          py::arg("scene"), py::arg("scene_world"))
      .def_property_readonly("group_ids", &Localiser::group_ids)
      .def_property_readonly("used_members", &Localiser::used_members);
}

}  // namespace genlfd::bindings
