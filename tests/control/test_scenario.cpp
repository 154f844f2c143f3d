// The typed scenario of lib (the description a task file is read into): validate() names the offending
// field, the model's limits are honoured, and a case runs as a stack built by hand does.

#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "manip/control/scenario.hpp"
#include "manip/error.hpp"
#include "test_support.hpp"

namespace manip::control {
namespace {

Scenario panda_scenario() {
  Scenario s;
  s.robot = std::make_shared<const Robot>(Robot::from_urdf_file(test::control_robot_path("panda.urdf")));
  TaskSpec tip;
  tip.name = "tip";
  tip.links = {"panda_hand_tcp"};
  s.tasks.push_back(tip);
  TaskSpec m;
  m.name = "M";
  m.kind = TaskSpec::Kind::Manipulability;
  m.priority = 1;
  m.links = {"panda_hand_tcp"};
  m.rows = task_rows::translation;
  TaskTarget target;
  target.M = SymMatrix::Identity(3, 3) * 0.2;
  m.reference.samples = {target};
  s.tasks.push_back(m);
  s.q0 = {(Eigen::VectorXd(7) << 0.1, -0.4, 0.2, -2.0, 0.1, 1.8, 0.5).finished()};
  s.steps = 20;
  return s;
}

// The message of validate() on the scenario changed by `edit`.
template <class Edit>
std::string refusal(Edit edit) {
  Scenario s = panda_scenario();
  edit(s);
  try {
    s.validate();
  } catch (const InvalidInput& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(Scenario, ValidateNamesTheOffendingField) {
  const std::pair<std::string, std::string> cases[] = {
      {refusal([](Scenario& s) { s.tasks[1].name = "tip"; }), "tasks[1] 'tip': name: given twice"},
      {refusal([](Scenario& s) { s.tasks[0].name = "a/b"; }), "tasks[0]: name: expected letters"},
      {refusal([](Scenario& s) { s.tasks[0].links = {"hand"}; }), "tasks[0] 'tip': links: no link 'hand'"},
      {refusal([](Scenario& s) {
         s.tasks[0].rows = {0, 5};
       }),
       "tasks[0] 'tip': task 'tip': position rows"},
      {refusal([](Scenario& s) { s.tasks[1].reference.samples[0].M = SymMatrix::Identity(2, 2); }),
       "tasks[1] 'M': reference sample 0: task 'M': expected a desired ellipsoid of size 3 x 3"},
      {refusal([](Scenario& s) { s.tasks[1].gain.kind = GainSpec::Kind::Precision; }),
       "tasks[1] 'M': gain: a precision gain needs a reference with a covariance"},
      {refusal([](Scenario& s) { s.tasks[0].joints = {"panda_joint9"}; }),
       "tasks[0] 'tip': joints: no moving joint"},
      {refusal([](Scenario& s) { s.q0[0](3) = 0.0; }),
       "q0[0]: joint 'panda_joint4' at 0 is outside its limits [-3.0718, -0.0698]"},
      {refusal([](Scenario& s) { s.q0[0].resize(3); }), "q0[0]: expected 7 finite joint positions"},
      {refusal([](Scenario& s) { s.dt = 0.0; }), "simulation: dt: expected a period > 0 s"},
      {refusal([](Scenario& s) { s.steps = -1; }), "simulation: steps: expected N >= 0"},
      {refusal([](Scenario& s) { s.tasks.clear(); }), "tasks: expected at least one task"}};
  for (const auto& [got, expected] : cases) EXPECT_NE(got.find(expected), std::string::npos) << got;
  EXPECT_EQ(refusal([](Scenario& s) { s.model_limits = false, s.q0[0](3) = 0.0; }), "(accepted)");
}

TEST(Scenario, HonoursTheModelsLimitsUnlessToldNot) {
  Scenario s = panda_scenario();
  const JointLimits limits = s.effective_limits();
  EXPECT_EQ(limits.lower, s.robot->q_min());
  EXPECT_EQ(limits.velocity, s.robot->qdot_max());
  s.limits.velocity = Eigen::VectorXd::Constant(7, 0.1);
  EXPECT_EQ(s.effective_limits().velocity, s.limits.velocity);
  EXPECT_EQ(s.effective_limits().lower, s.robot->q_min())
      << "each kind given replaces only the model's of its kind";
  const StackTrajectory r = s.simulate(0);
  EXPECT_LE(r.qdot.cwiseAbs().maxCoeff(), 0.1 + 1e-12);
  s.model_limits = false;
  s.limits = JointLimits{};
  EXPECT_EQ(s.effective_limits().lower.size(), 0);
}

TEST(Scenario, ACaseRunsAsTheStackBuiltByHand) {
  const Scenario s = panda_scenario();
  const StackTrajectory a = s.simulate(0);
  auto stack = s.build_stack();
  std::vector<TaskReference> references = {s.tasks[0].reference, s.tasks[1].reference};
  const StackTrajectory b = simulate(*stack, references, s.q0[0], s.steps);
  EXPECT_EQ(a.q, b.q);
  EXPECT_LT(a.error[1](a.error[1].size() - 1), a.error[1](0)) << "the ellipsoid approaches its target";
  EXPECT_LT(a.error[0].maxCoeff(), 1e-3) << "the held tip stays (m)";
}

}  // namespace
}  // namespace manip::control
