// The one-tip tracking scenario of manip-track's flags as lib's typed description (track_scenario.hpp):
// every rule of validate() without a process, one test per rule, each asserting that the message names
// the field (and fails if the rule is removed: the scenario is then accepted, or refused for another
// reason); the product of cases, shards' first case, the flag names, and the batch simulation.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <string>

#include "manip/control/robot_state.hpp"
#include "manip/control/track_scenario.hpp"
#include "manip/control/velocity.hpp"
#include "manip/error.hpp"
#include "test_support.hpp"

namespace manip::control {
namespace {

// A 3-link planar arm (links of 1 m, no limits), rows 0,1 (D = 2, Mandel 3, two position rows), one q0 and
// a fixed target ellipsoid: a valid scenario of the geometric controller.
TrackScenario planar() {
  TrackScenario s;
  s.robot = std::make_shared<const Robot>(planar_chain({1.0, 1.0, 1.0}));
  s.robot_name = "planar";
  s.tip = "ee";
  s.q0 = {Eigen::Vector3d(0.3, 0.5, 0.4)};
  s.target_M = {Eigen::Vector2d(2.0, 0.5), Eigen::Vector2d(0.5, 1.0)};
  s.steps = 5;
  return s;
}

// A reference run of three samples (t = 0, 0.02, 0.04) with M and x.
TrackTarget reference_run() {
  TrackTarget t;
  t.kind = TrackTarget::Kind::Reference;
  t.label = "ref.h5: /runs/0000";
  t.t = Eigen::Vector3d(0.0, 0.02, 0.04);
  t.dt = 0.02;
  for (int k = 0; k < 3; ++k) {
    t.M.push_back(SymMatrix::Identity(2, 2) * (1.0 + 0.1 * k));
    t.x.push_back(Eigen::Vector2d(1.5, 0.5 + 0.1 * k));
  }
  return t;
}

TrackTarget path() {
  TrackTarget t;
  t.kind = TrackTarget::Kind::Path;
  t.label = "path.csv";
  t.t = Eigen::Vector2d(0.0, 0.1);
  t.dt = 0.1;
  t.x = {Eigen::Vector2d(1.5, 0.5), Eigen::Vector2d(1.5, 0.6)};
  return t;
}

// The message of validate() on planar() changed by `edit`, or "(accepted)".
template <class Edit>
std::string refusal(Edit edit, const FieldNames& names = {}) {
  TrackScenario s = planar();
  edit(s);
  try {
    s.validate(names);
  } catch (const InvalidInput& e) {
    return e.what();
  }
  return "(accepted)";
}

template <class Edit>
void expect_refused_at(const char* file, int line, Edit edit, const std::string& message) {
  const std::string got = refusal(edit);
  if (got.find(message) == std::string::npos)
    ADD_FAILURE_AT(file, line) << "expected a message containing\n  " << message << "\ngot\n  " << got;
}

// EXPECT_REFUSED(edit, message): validate() of the edited scenario refuses it with `message` in its text.
#define EXPECT_REFUSED(...) expect_refused_at(__FILE__, __LINE__, __VA_ARGS__)

TEST(TrackScenario, TheBaseScenarioIsValid) {
  EXPECT_EQ(refusal([](TrackScenario&) {}), "(accepted)");
}

TEST(TrackScenarioRule, GainAndDiagonalGainExclude) {
  EXPECT_REFUSED(
      [](TrackScenario& s) {
        s.gain_M = 2.0;
        s.gain_M_diagonal = Eigen::Vector3d(1, 1, 1);
      },
      "gain_M and gain_M_diagonal: give one of them");
}

TEST(TrackScenarioRule, RobotIsRequired) {
  EXPECT_REFUSED([](TrackScenario& s) { s.robot.reset(); }, "robot is required");
}

TEST(TrackScenarioRule, TipIsALinkOfTheRobot) {
  TrackScenario s = planar();
  s.tip = "hand";
  EXPECT_THROW(s.validate(), ModelError);
}

TEST(TrackScenarioRule, WeightsHaveOneEntryPerJoint) {
  EXPECT_REFUSED([](TrackScenario& s) { s.weights = Eigen::Vector2d(1, 1); },
                 "weights: expected 3 entries, got 2");
}

TEST(TrackScenarioRule, WeightsArePositive) {
  EXPECT_REFUSED([](TrackScenario& s) { s.weights = Eigen::Vector3d(1, 0, 1); },
                 "weights: expected positive limits, got 1,0,1");
}

TEST(TrackScenarioRule, TaskRowsAreIndicesFrom0To5) {
  EXPECT_REFUSED([](TrackScenario& s) { s.task_rows = Eigen::Vector2d(0, 7); },
                 "task_rows: expected row indices in 0..5, got 7");
  EXPECT_REFUSED([](TrackScenario& s) { s.task_rows = Eigen::Vector2d(0, 0.5); },
                 "task_rows: expected row indices in 0..5, got 0.5");
}

TEST(TrackScenarioRule, InitialConfigurationsHaveOneEntryPerJoint) {
  EXPECT_REFUSED([](TrackScenario& s) { s.q0.push_back(Eigen::Vector2d(0, 0)); },
                 "q0 #2: expected 3 joint positions (planar has 3 joints), got 2");
}

TEST(TrackScenarioRule, AnInitialConfigurationIsRequired) {
  EXPECT_REFUSED([](TrackScenario& s) { s.q0.clear(); }, "q0 or q0_sampling is required");
}

TEST(TrackScenarioRule, ASeedNeedsASampling) {
  EXPECT_REFUSED([](TrackScenario& s) { s.q0_seed = true; }, "q0_seed: needs q0_sampling");
}

TEST(TrackScenarioRule, PathsAndAReferenceExclude) {
  EXPECT_REFUSED(
      [](TrackScenario& s) {
        s.target_M.clear();
        s.targets = {path()};
        s.reference = true;
      },
      "path and reference: give one of them");
}

TEST(TrackScenarioRule, APathHasOneColumnPerPositionRow) {
  EXPECT_REFUSED(
      [](TrackScenario& s) {
        s.target_M.clear();
        TrackTarget p = path();
        for (auto& x : p.x) x = Eigen::Vector3d(1, 1, 1);
        s.targets = {p};
      },
      "path.csv: 3 position columns, but the task (task_rows 0,1) has 2 position rows");
}

TEST(TrackScenarioRule, AReferenceRunHasXOrM) {
  EXPECT_REFUSED(
      [](TrackScenario& s) {
        s.target_M.clear();
        TrackTarget r = reference_run();
        r.M.clear();
        r.x.clear();
        s.targets = {r};
      },
      "ref.h5: /runs/0000: expected an x or M channel to track");
}

TEST(TrackScenarioRule, AReferenceRunsEllipsoidsHaveTheTasksSize) {
  EXPECT_REFUSED(
      [](TrackScenario& s) {
        s.target_M.clear();
        TrackTarget r = reference_run();
        for (auto& m : r.M) m = SymMatrix::Identity(3, 3);
        s.targets = {r};
      },
      "ref.h5: /runs/0000/M: 3 x 3 ellipsoids, but the task of planar (task_rows 0,1) gives 2 x 2");
}

TEST(TrackScenarioRule, AReferenceRunsPositionsHaveTheTasksRows) {
  EXPECT_REFUSED(
      [](TrackScenario& s) {
        s.target_M.clear();
        TrackTarget r = reference_run();
        for (auto& x : r.x) x = Eigen::Vector3d(1, 1, 1);
        s.targets = {r};
      },
      "ref.h5: /runs/0000/x: 3 columns, but the task (task_rows 0,1) has 2 position rows");
}

TEST(TrackScenarioRule, APrecisionGainNeedsTheRunsCovariance) {
  EXPECT_REFUSED(
      [](TrackScenario& s) {
        s.target_M.clear();
        s.targets = {reference_run()};
        s.reference = true;
        s.gain_M_precision = PrecisionGain::Diagonal;
      },
      "ref.h5: /runs/0000/M_cov: missing, needed by gain_M_precision");
}

TEST(TrackScenarioRule, APrecisionGainNeedsSPDCovariances) {
  EXPECT_REFUSED(
      [](TrackScenario& s) {
        s.target_M.clear();
        TrackTarget r = reference_run();
        r.M_cov = std::vector<MandelMatrix>(3, MandelMatrix::Identity(3, 3));
        (*r.M_cov)[1] = -MandelMatrix::Identity(3, 3);
        s.targets = {r};
        s.reference = true;
        s.gain_M_precision = PrecisionGain::Full;
      },
      "ref.h5: /runs/0000/M_cov[1]: ");
}

TEST(TrackScenarioRule, APrecisionGainNeedsAReference) {
  EXPECT_REFUSED([](TrackScenario& s) { s.gain_M_precision = PrecisionGain::Diagonal; },
                 "gain_M_precision: needs a reference with M_cov");
}

TEST(TrackScenarioRule, TargetEllipsoidAndTargetConfigurationExclude) {
  EXPECT_REFUSED([](TrackScenario& s) { s.target_q = Eigen::Vector3d(0.1, 0.2, 0.3); },
                 "target_M and target_q: give one");
}

TEST(TrackScenarioRule, TheTargetEllipsoidHasDRows) {
  EXPECT_REFUSED([](TrackScenario& s) { s.target_M.push_back(Eigen::Vector2d(0, 0)); },
                 "target_M: expected a 2 x 2 matrix (rows separated by ';'), got 3 rows");
}

TEST(TrackScenarioRule, TheTargetEllipsoidsRowsHaveDEntries) {
  EXPECT_REFUSED([](TrackScenario& s) { s.target_M[1] = Eigen::Vector3d(0.5, 1, 0); },
                 "target_M row 2: expected 2 entries, got 3");
}

TEST(TrackScenarioRule, TheTargetEllipsoidIsSPD) {
  EXPECT_REFUSED(
      [](TrackScenario& s) {
        s.target_M = {Eigen::Vector2d(1, 2), Eigen::Vector2d(2, 1)};
      },
      "target_M");
  const std::string message = refusal([](TrackScenario& s) {
    s.target_M = {Eigen::Vector2d(1, 2), Eigen::Vector2d(2, 1)};
  });
  EXPECT_EQ(message.rfind("target_M", 0), 0u) << message;
}

TEST(TrackScenarioRule, TheTargetConfigurationHasOneEntryPerJoint) {
  EXPECT_REFUSED(
      [](TrackScenario& s) {
        s.target_M.clear();
        s.target_q = Eigen::Vector2d(0.1, 0.2);
      },
      "target_q: expected 3 joint positions (planar has 3 joints), got 2");
}

TEST(TrackScenarioRule, TheTargetConfigurationsEllipsoidIsSPD) {
  EXPECT_REFUSED(
      [](TrackScenario& s) {
        s.target_M.clear();
        s.target_q = Eigen::Vector3d(0, 0, 0);  // stretched: J has rank 1
      },
      "target_q: the ellipsoid of this configuration");
}

TEST(TrackScenarioRule, TheDirectionHasDEntries) {
  EXPECT_REFUSED([](TrackScenario& s) { s.direction = Eigen::Vector3d(1, 0, 0); },
                 "direction: expected 2 entries, got 3");
}

TEST(TrackScenarioRule, AFixedEllipsoidExcludesTheReferencesEllipsoids) {
  EXPECT_REFUSED([](TrackScenario& s) { s.targets = {reference_run()}; },
                 "target_M/target_q: the reference already gives the ellipsoids");
}

TEST(TrackScenarioRule, HoldingThePositionExcludesTheReferencesPositions) {
  EXPECT_REFUSED(
      [](TrackScenario& s) {
        s.target_M.clear();
        s.targets = {reference_run()};
        s.hold_position = true;
      },
      "hold_position: the reference already gives the positions");
}

TEST(TrackScenarioRule, ATargetIsRequired) {
  EXPECT_REFUSED([](TrackScenario& s) { s.target_M.clear(); },
                 "no target: give reference, path, target_M, target_q or hold_position");
}

TEST(TrackScenarioRule, APositionTargetNeedsPositionRows) {
  EXPECT_REFUSED(
      [](TrackScenario& s) {
        s.target_M.clear();
        s.task_rows = Eigen::VectorXd::Constant(1, 5.0);
        s.hold_position = true;
      },
      "position target: the task (task_rows 5) has no position rows (0..2)");
}

TEST(TrackScenarioRule, AnEllipsoidControllerNeedsATargetEllipsoid) {
  EXPECT_REFUSED(
      [](TrackScenario& s) {
        s.target_M.clear();
        s.hold_position = true;
        s.controller = TrackController::Euclidean;
      },
      "controller euclidean: needs a target ellipsoid (reference with M, target_M or target_q)");
}

TEST(TrackScenarioRule, ThePositionControllerNeedsAPositionTarget) {
  EXPECT_REFUSED([](TrackScenario& s) { s.controller = TrackController::Position; },
                 "controller position: needs a position target (reference with x, path or hold_position)");
}

TEST(TrackScenarioRule, TheNullspacePriorityNeedsAPositionTarget) {
  EXPECT_REFUSED([](TrackScenario& s) { s.priority = Priority::Secondary; },
                 "priority nullspace: needs a position target (reference with x, path or hold_position)");
}

TEST(TrackScenarioRule, TheCompatibilityIndexNeedsADirection) {
  EXPECT_REFUSED([](TrackScenario& s) { s.controller = TrackController::Compatibility; },
                 "controller compatibility: needs direction");
}

TEST(TrackScenarioRule, AccelerationControlIsGeometricOnly) {
  EXPECT_REFUSED(
      [](TrackScenario& s) {
        s.acceleration = true;
        s.controller = TrackController::Euclidean;
      },
      "order acceleration: only with controller geometric");
}

TEST(TrackScenarioRule, AGradientBaselineTakesAScalarGain) {
  EXPECT_REFUSED(
      [](TrackScenario& s) {
        s.controller = TrackController::Volume;
        s.gain_M_diagonal = Eigen::Vector3d(1, 1, 1);
      },
      "controller volume: a gradient baseline takes a scalar gain_M (alpha)");
  EXPECT_REFUSED(
      [](TrackScenario& s) {
        s.controller = TrackController::Stein;
        s.target_M.clear();
        TrackTarget r = reference_run();
        r.M_cov = std::vector<MandelMatrix>(3, MandelMatrix::Identity(3, 3));
        s.targets = {r};
        s.reference = true;
        s.gain_M_precision = PrecisionGain::Full;
      },
      "controller stein: a gradient baseline takes a scalar gain_M (alpha)");
}

TEST(TrackScenarioRule, TheDiagonalGainHasMandelSize) {
  EXPECT_REFUSED([](TrackScenario& s) { s.gain_M_diagonal = Eigen::Vector2d(1, 1); },
                 "gain_M_diagonal: expected 3 entries, got 2");
}

TEST(TrackScenarioRule, TheNullspaceDampingIsFiniteAndNonNegative) {
  EXPECT_REFUSED([](TrackScenario& s) { s.nullspace_damping = -1.0; },
                 "nullspace_damping: must be finite and >= 0");
  EXPECT_REFUSED([](TrackScenario& s) { s.nullspace_damping = std::numeric_limits<double>::infinity(); },
                 "nullspace_damping: must be finite and >= 0");
}

TEST(TrackScenarioRule, TheTaskPriorityLawNeedsTheNullspacePriority) {
  EXPECT_REFUSED([](TrackScenario& s) { s.nullspace_law = NullspaceLaw::TaskPriority; },
                 "nullspace_law task-priority: only with priority nullspace and a manipulability tracking "
                 "controller");
}

TEST(TrackScenarioRule, TheProjectedJacobianLawNeedsTheVelocityOrder) {
  EXPECT_REFUSED(
      [](TrackScenario& s) {
        s.priority = Priority::Secondary;
        s.hold_position = true;
        s.acceleration = true;
        s.nullspace_law = NullspaceLaw::ProjectedJacobian;
      },
      "nullspace_law projected-jacobian: only with order velocity");
  // A caller names the law its own way (manip-track: its --nullspace-law task-priority).
  TrackScenario s = planar();
  s.nullspace_law = NullspaceLaw::ProjectedJacobian;
  try {
    s.validate({{"nullspace_law", "--nullspace-law"}, {"law projected-jacobian", "task-priority"}});
    ADD_FAILURE() << "accepted";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("--nullspace-law task-priority: only with priority nullspace"),
              std::string::npos)
        << e.what();
  }
}

TEST(TrackScenarioRule, TheDampingIsValid) {
  EXPECT_REFUSED([](TrackScenario& s) { s.damping_lambda = -0.1; }, "damping: expected finite lambda >= 0");
}

TEST(TrackScenarioRule, APostureNeedsAVelocityMainTaskManipulabilityController) {
  EXPECT_REFUSED(
      [](TrackScenario& s) {
        s.posture = Eigen::Vector3d(0, 0, 0);
        s.acceleration = true;
      },
      "posture: only with a manipulability controller, priority main, order velocity");
}

TEST(TrackScenarioRule, ThePostureHasOneEntryPerJoint) {
  EXPECT_REFUSED([](TrackScenario& s) { s.posture = Eigen::Vector2d(0, 0); },
                 "posture: expected 3 joint positions (planar has 3 joints), got 2");
}

TEST(TrackScenarioRule, ThePostureGainHasOneOrNEntries) {
  EXPECT_REFUSED(
      [](TrackScenario& s) {
        s.posture = Eigen::Vector3d(0, 0, 0);
        s.posture_gain = Eigen::Vector2d(1, 1);
      },
      "posture_gain: expected 1 or 3 entries, got 2");
}

TEST(TrackScenarioRule, APostureGainNeedsAPosture) {
  EXPECT_REFUSED([](TrackScenario& s) { s.posture_gain = Eigen::VectorXd::Ones(1); },
                 "posture_gain: needs posture");
}

TEST(TrackScenarioRule, LowerLimitsHaveOneEntryPerJoint) {
  EXPECT_REFUSED([](TrackScenario& s) { s.limits.lower = Eigen::Vector2d(-1, -1); },
                 "q_min: expected 3 entries, got 2");
}

TEST(TrackScenarioRule, UpperLimitsHaveOneEntryPerJoint) {
  EXPECT_REFUSED([](TrackScenario& s) { s.limits.upper = Eigen::Vector2d(1, 1); },
                 "q_max: expected 3 entries, got 2");
}

TEST(TrackScenarioRule, SpeedLimitsHaveOneEntryPerJoint) {
  EXPECT_REFUSED([](TrackScenario& s) { s.limits.velocity = Eigen::Vector2d(1, 1); },
                 "qdot_max: expected 3 entries, got 2");
}

TEST(TrackScenarioRule, TheLimitsAreConsistent) {
  EXPECT_REFUSED(
      [](TrackScenario& s) {
        s.limits.lower = Eigen::Vector3d(-1, -1, -1);
        s.limits.upper = Eigen::Vector3d(1, -2, 1);
      },
      "joint limits: a lower bound exceeds its upper bound");
}

TEST(TrackScenarioRule, SamplingAroundNeedsAnInitialConfiguration) {
  EXPECT_REFUSED(
      [](TrackScenario& s) {
        s.q0.clear();
        s.q0_sampling = PostureSampling{PostureSampling::Kind::Around, 5, 0.1, 0};
      },
      "q0_sampling around: needs q0 (the configuration sampled around)");
}

TEST(TrackScenarioRule, SamplingWithinTheLimitsNeedsLimits) {
  EXPECT_REFUSED(
      [](TrackScenario& s) {
        s.q0_sampling = PostureSampling{PostureSampling::Kind::Uniform, 5, 0.0, 0};
        s.q0_sampling_label = "uniform:5";
      },
      "q0_sampling 'uniform:5': planar has no position limits; give q_min and q_max");
}

TEST(TrackScenarioRule, TheSamplingIsBounded) {
  EXPECT_REFUSED(
      [](TrackScenario& s) {
        s.q0_sampling = PostureSampling{PostureSampling::Kind::Grid, 200, 0.0, 0};
        s.q0_sampling_label = "grid:200";
        s.limits.lower = Eigen::Vector3d(-1, -1, -1);
        s.limits.upper = Eigen::Vector3d(1, 1, 1);
      },
      "q0_sampling 'grid:200': posture sampling on a grid: 200^3 postures, more than 10^6");
}

TEST(TrackScenarioRule, InitialConfigurationsAreWithinTheLimits) {
  EXPECT_REFUSED(
      [](TrackScenario& s) {
        s.limits.lower = Eigen::Vector3d(-1, -1, -1);
        s.limits.upper = Eigen::Vector3d(1, 0.4, 1);
      },
      "initial configuration #1: joint 'joint2' at 0.5 is outside its limits [-1, 0.4] (model_limits = false "
      "ignores the model's)");
}

TEST(TrackScenarioRule, ThePeriodIsPositive) {
  EXPECT_REFUSED([](TrackScenario& s) { s.dt = 0.0; }, "dt: expected a period > 0 s, got 0");
  EXPECT_REFUSED([](TrackScenario& s) { s.dt = std::nan(""); }, "dt: expected a period > 0 s");
}

TEST(TrackScenarioRule, TheStepsAreNonNegative) {
  EXPECT_REFUSED([](TrackScenario& s) { s.steps = -1; }, "steps: expected N >= 0, got -1");
}

TEST(TrackScenarioRule, PairingNeedsAsManyTargetsAsConfigurations) {
  EXPECT_REFUSED(
      [](TrackScenario& s) {
        s.q0.push_back(Eigen::Vector3d(0.1, 0.2, 0.3));
        s.pair = true;
      },
      "pair: 2 initial configurations but 1 targets");
}

TEST(TrackScenarioRule, TheResultsFitInMemory) {
  TrackScenario s = planar();
  s.steps = 2000000000;
  const TrackBatch b = resolve(s);
  try {
    b.require_fits();
    ADD_FAILURE() << "accepted";
  } catch (const InvalidInput& e) {
    EXPECT_PRED_FORMAT2(::testing::IsSubstring, "more than 4 GB: lower steps or split the batch", e.what());
  }
  s.steps = 100;
  EXPECT_NO_THROW(resolve(s).require_fits());
}

TEST(TrackScenario, ACallerNamesTheFieldsItsOwnWay) {
  const FieldNames flags = {{"gain_M", "--gain-M"}, {"gain_M_diagonal", "--gain-M-diag"}};
  EXPECT_EQ(refusal(
                [](TrackScenario& s) {
                  s.gain_M = 2.0;
                  s.gain_M_diagonal = Eigen::Vector3d(1, 1, 1);
                },
                flags),
            "--gain-M and --gain-M-diag: give one of them (--gain-M-diag is the whole K_M)");
}

TEST(TrackScenario, TheDefaultControllerFollowsTheTarget) {
  EXPECT_EQ(resolve(planar()).controller, TrackController::Geometric);
  TrackScenario s = planar();
  s.target_M.clear();
  s.hold_position = true;
  EXPECT_EQ(resolve(s).controller, TrackController::Position);
  EXPECT_EQ(controller_name(TrackController::CholeskyJacobian), "cholesky-jacobian");
  EXPECT_EQ(track_controllers().size(), 9u);
}

TEST(TrackScenario, CasesAreTheProductOfConfigurationsAndTargetsConfigurationsOuter) {
  TrackScenario s = planar();
  s.target_M.clear();
  TrackTarget second = reference_run();
  second.label = "ref.h5: /runs/0001";
  second.t = Eigen::Vector3d(1.0, 1.1, 1.2);
  second.dt = 0.1;
  s.targets = {reference_run(), second};
  s.reference = true;
  s.steps.reset();
  s.q0.push_back(Eigen::Vector3d(0.1, 0.2, 0.3));
  const TrackBatch b = resolve(s);
  ASSERT_EQ(b.cases.size(), 4u);
  const std::size_t expected[4][2] = {{0, 0}, {0, 1}, {1, 0}, {1, 1}};
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(b.cases[i].q0_index, expected[i][0]);
    EXPECT_EQ(b.cases[i].target_index, expected[i][1]);
    EXPECT_EQ(b.cases[i].q0, s.q0[expected[i][0]]);
  }
  // Each case takes its target's time grid and length, and the finite-difference velocity of x.
  EXPECT_DOUBLE_EQ(b.cases[1].t0, 1.0);
  EXPECT_DOUBLE_EQ(b.cases[1].simulation.dt, 0.1);
  EXPECT_EQ(b.cases[1].simulation.steps, 2);
  ASSERT_EQ(b.cases[0].reference.x_dot.size(), 3u);
  EXPECT_NEAR(b.cases[0].reference.x_dot[0](1), 0.1 / 0.02, 1e-12);
  EXPECT_EQ(b.cases[0].reference.x_dot[2], Eigen::Vector2d::Zero());

  s.pair = true;
  const TrackBatch paired = resolve(s);
  ASSERT_EQ(paired.cases.size(), 2u);
  EXPECT_EQ(paired.cases[1].q0_index, 1u);
  EXPECT_EQ(paired.cases[1].target_index, 1u);
}

TEST(TrackScenario, SampledConfigurationsFollowTheGivenOnes) {
  TrackScenario s = planar();
  s.limits.lower = Eigen::Vector3d(-1, -1, -1);
  s.limits.upper = Eigen::Vector3d(1, 1, 1);
  s.q0_sampling = PostureSampling{PostureSampling::Kind::Grid, 2, 0.0, 0};
  const TrackBatch b = resolve(s);
  ASSERT_EQ(b.q0.size(), 9u);
  EXPECT_EQ(b.q0.front(), s.q0.front());
  EXPECT_EQ(b.q0[1], Eigen::Vector3d(-1, -1, -1));
  EXPECT_EQ(b.cases.size(), 9u);
}

TEST(TrackScenario, AShardKeepsItsCasesAndTheirIndexInTheBatch) {
  TrackScenario s = planar();
  for (int k = 0; k < 5; ++k) s.q0.push_back(Eigen::Vector3d(0.1 * k, 0.2, 0.3));
  TrackBatch b = resolve(s);
  b.keep(2, 5);
  ASSERT_EQ(b.cases.size(), 3u);
  EXPECT_EQ(b.first_case, 2u);
  EXPECT_EQ(b.cases.front().q0_index, 2u);
  b.keep(1, 2);
  EXPECT_EQ(b.first_case, 3u);
  EXPECT_EQ(b.cases.front().q0_index, 3u);
}

TEST(TrackScenario, TheBatchIsTheSameOnAnyNumberOfThreadsAndCaseByCase) {
  TrackScenario s = planar();
  for (int k = 0; k < 6; ++k) s.q0.push_back(Eigen::Vector3d(0.2 + 0.1 * k, 0.5, 0.4));
  s.steps = 20;
  const TrackBatch b = resolve(s);
  const auto one = b.simulate_all(1);
  const auto three = b.simulate_all(3);
  ASSERT_EQ(one.size(), 7u);
  for (std::size_t i = 0; i < one.size(); ++i) {
    EXPECT_EQ(one[i].trajectory.q, three[i].trajectory.q) << i;
    EXPECT_EQ(one[i].trajectory.q, b.simulate(i).trajectory.q) << i;
    EXPECT_EQ(one[i].step_time.size(), 21);
  }
  // The geometric controller converges on the fixed target.
  EXPECT_LT(one[0].trajectory.distance(20), one[0].trajectory.distance(0));
}

// The batch's stacks (make_stack) against the controller of velocity.hpp that they replaced, and against
// test_support.hpp's position and gradient laws (the formulas of the controllers they replaced), over 40
// steps of simulation.cpp's loop: every controller, both priorities, both laws of the controller, a posture
// with a zero gain, a constant damping (which the joint-space levels do not see).
TEST(TrackScenario, TheVelocityStacksReproduceTheControllersTheyReplaced) {
  struct Case {
    TrackController controller;
    Priority priority;
    NullspaceLaw law;
    bool posture;
    Damping::Rule damping;
  };
  using K = TrackController;
  const auto S = Priority::Secondary, M = Priority::Main;
  const auto P = NullspaceLaw::Projected, J = NullspaceLaw::ProjectedJacobian;
  const auto R = Damping::Rule::ByLevel, C = Damping::Rule::Constant;
  const std::vector<Case> cases = {{K::Geometric, M, P, false, R},     {K::Geometric, M, P, true, R},
                                   {K::Geometric, M, P, true, C},      {K::Geometric, S, P, false, R},
                                   {K::Geometric, S, J, false, R},     {K::Euclidean, S, J, false, C},
                                   {K::Cholesky, M, P, false, R},      {K::CholeskyJacobian, S, P, false, R},
                                   {K::Stein, M, P, false, C},         {K::Stein, S, P, false, R},
                                   {K::Volume, S, P, false, R},        {K::LogVolume, M, P, false, R},
                                   {K::Compatibility, S, P, false, C}, {K::Position, M, P, false, R},
                                   {K::Position, M, P, false, C}};
  for (const Case& c : cases) {
    TrackScenario s;
    s.robot = std::make_shared<const Robot>(planar_chain({1.0, 1.0, 1.0, 1.0}));
    s.robot_name = "planar";
    s.tip = "ee";
    s.q0 = {Eigen::Vector4d(0.3, 0.5, 0.4, -0.6)};
    s.target_M = {Eigen::Vector2d(2.0, 0.5), Eigen::Vector2d(0.5, 1.0)};
    s.steps = 40;
    s.controller = c.controller;
    s.priority = c.priority;
    s.hold_position = c.priority == S;
    if (c.controller == K::Position) {  // a path from x(q0) = (1.28, 0.63) 0.2 m along x, 41 samples
      TrackTarget line;
      line.kind = TrackTarget::Kind::Path;
      line.label = "line";
      line.dt = 0.01;
      line.t = Eigen::VectorXd::LinSpaced(41, 0.0, 0.4);
      for (int i = 0; i <= 40; ++i) line.x.push_back(Eigen::Vector2d(1.28 + 0.005 * i, 0.63));
      s.targets = {line};
      s.target_M.clear();
    }
    s.nullspace_law = c.law;
    s.damping = c.damping;
    if (c.damping == C) s.damping_lambda = 0.2;
    if (c.controller == K::Compatibility) s.direction = Eigen::Vector2d(0.6, 0.8);
    if (c.controller == K::Stein || c.controller == K::Volume) s.gain_M = 0.3;
    if (c.posture) {
      s.posture = Eigen::Vector4d(0.1, 0.0, -0.2, 0.3);
      s.posture_gain = Eigen::Vector4d(2.0, 0.0, 1.0, 0.5);
    }
    const TrackBatch b = resolve(s);
    const std::string label = controller_name(c.controller) + (c.priority == S ? " nullspace " : " main ") +
                              law_name(c.law) + (c.posture ? " posture" : "") +
                              (c.damping == C ? " constant damping" : "");
    std::unique_ptr<Controller> old;
    if (c.controller == K::Position) {
      old = std::make_unique<test::PositionLaw>(b.dims, b.gain_x, b.damping);
    } else if (c.controller == K::Stein || c.controller == K::Volume || c.controller == K::LogVolume ||
               c.controller == K::Compatibility) {
      const Objective objective = c.controller == K::Stein       ? Objective::SteinDivergence
                                  : c.controller == K::Volume    ? Objective::Volume
                                  : c.controller == K::LogVolume ? Objective::LogVolume
                                                                 : Objective::CompatibilityIndex;
      old = std::make_unique<test::GradientLaw>(b.dims, objective, c.priority == S, b.alpha, b.gain_x,
                                                b.damping);
    } else {
      TrackingSettings t;
      t.formulation = c.controller == K::Geometric   ? Formulation::Geometric
                      : c.controller == K::Euclidean ? Formulation::Euclidean
                      : c.controller == K::Cholesky  ? Formulation::Cholesky
                                                     : Formulation::CholeskyJacobian;
      t.priority = c.priority;
      t.gain_M = b.gain_M;
      t.gain_x = b.gain_x;
      t.nullspace = c.law;
      t.damping = b.damping;
      t.posture = b.posture;
      t.posture_gain = b.posture_gain;
      old = std::make_unique<ManipulabilityTracking>(b.dims, t);
    }
    RobotStateProvider provider(*b.robot, b.spec);
    const TrackCase& k = b.cases.front();
    const Trajectory expected = simulate(provider, *old, k.reference, k.q0, k.simulation);
    const Trajectory got = b.simulate(0).trajectory;
    EXPECT_LT((got.q - expected.q).cwiseAbs().maxCoeff(), 1e-12) << label;
    EXPECT_LT((got.x - expected.x).cwiseAbs().maxCoeff(), 1e-12) << label;
    EXPECT_LT((got.qdot - expected.qdot).cwiseAbs().maxCoeff(), 1e-10) << label;
    ASSERT_EQ(got.distance.size(), expected.distance.size()) << label;
    if (got.distance.size() > 0) {
      EXPECT_LT((got.distance - expected.distance).cwiseAbs().maxCoeff(), 1e-12) << label;
    }
    EXPECT_EQ(got.position_error.size(), expected.position_error.size()) << label;
    EXPECT_GT((got.q.col(40) - got.q.col(0)).norm(), 1e-3) << label;  // the controller did act
  }
}

// A command that overflows is named in the words of the controllers the stacks replaced (manip-track's
// messages): a posture or gradient term formed without a pseudo-inverse solve said "controller: ...".
TEST(TrackScenario, AnOverflowingCommandIsNamedAsBefore) {
  for (const bool posture : {true, false}) {
    TrackScenario s = planar();
    if (posture) {
      s.posture = Eigen::Vector3d::Zero();
      s.posture_gain = Eigen::VectorXd::Constant(1, 1e308);
    } else {
      s.controller = TrackController::Volume;
      s.target_M.clear();
      s.priority = Priority::Secondary;
      s.hold_position = true;
      s.gain_M = 1e308;
    }
    try {
      resolve(s).simulate(0);
      ADD_FAILURE() << "accepted";
    } catch (const ComputationError& e) {
      EXPECT_NE(std::string(e.what()).find("simulation step 0: controller: the command is not finite"),
                std::string::npos)
          << e.what();
    }
  }
}

TEST(TrackScenario, AFailingCaseIsReportedWithItsIndexInTheBatch) {
  TrackScenario s = planar();
  s.q0.push_back(Eigen::Vector3d(0.1, 0.2, 0.3));
  TrackBatch b = resolve(s);
  b.first_case = 7;
  b.cases[1].q0 = Eigen::Vector2d(0, 0);  // refused by the simulation
  try {
    b.simulate_all(2);
    ADD_FAILURE() << "accepted";
  } catch (const InvalidInput& e) {
    EXPECT_EQ(std::string(e.what()).rfind("run 8: ", 0), 0u) << e.what();
  }
}

}  // namespace
}  // namespace manip::control
