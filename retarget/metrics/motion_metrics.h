// Retargeting-quality metrics of a robot motion (metrics.md "Robot-side metrics", the IK-EER
// paper's retargeting table) and the BEAT2 L1 diversity: pure functions over plain arrays, so
// ik_init, ikeer_refine, the filters and the evaluation all score motion the same way.
//
// Conventions shared by every function:
// - Point trajectories are (T, 3P) matrices: point p at frame t in columns 3p..3p+2 (x, y, z),
//   metres, in the robot world frame W (Z-up); the ground is the plane z = ground_z.
// - "Undefined" results are quiet NaN, never 0: a skating velocity with no ground contact at
//   all, a contact distance with no human contact frame, a jerk of fewer than 4 frames. Reports
//   must print them as NaN (the paper's table does: "NaN (feet never in contact)").
// - Bad input (mismatched sizes, non-finite values where a number is needed, fps <= 0) throws
//   ikeer::Error naming the function and the argument.
//
// Definitions:
//   G_MPJPE  (PBHC measure_traj.py, PHUMA motion_adaptation.py): mean over frames and keypoints
//            of ‖p_robot − p_target‖ (m), global frame. The keypoint set is the caller's and must
//            be reported; PHUMA uses 12 (hips, knees, ankles, shoulders, elbows, wrists; not the
//            pelvis or torso) against the *scaled* human keypoints.
//   Joint violation: per entry v[t, i] = max(0, l_i − q[t, i], q[t, i] − u_i) (rad) with limits
//            l = s·lower, u = s·upper; s = range_scale, 1 for the URDF limits (PHUMA reports at
//            s = 0.98, scaling about zero as it does). An entry violates when v > tolerance
//            (kJointViolationTolerance, 1e-9 rad: a float rounding such as 5.6e-17 rad at a
//            limit the solver clamps to is not a violation); entries within it count as 0.
//            Reported: max, mean over all T·N entries, mean over the violating entries, and the
//            fraction of frames with any violating entry.
//   Foot contact distance (PHUMA): mean of |z − ground_z| over the (frame, foot point) pairs
//            whose *human* foot is in contact (contact value > 0.5), m. Points are the robot's
//            toe and heel points; each point names its contact column (e.g. 0 left, 1 right as
//            in FootContacts::contacts; PHUMA's per-point contacts map one-to-one).
//   Skating velocity (PHUMA): mean over the (t, point) pairs, t = 0..T−2, with the *robot*
//            point on the ground at frame t (|z(t) − ground_z| < height_threshold, 0.0025 m in
//            PHUMA) of the horizontal speed ‖p_xy(t+1) − p_xy(t)‖·fps (m/s).
//   Jerk     (PBHC eval_smoothness): ‖p[t+3] − 3p[t+2] + 3p[t+1] − p[t]‖·fps³ for t = 0..T−4,
//            mean over those frames and the effectors (wrists and feet), m/s³, at the stated
//            fps (the third forward difference: exact for cubics, p = a t³ gives 6‖a‖).
//   Penetration (holosoma `evaluate_penetration`, OmniRetarget's table): from the per-frame
//            deepest penetration (m; ground: how far the lowest point of the robot's collision
//            geometry is below the floor, self: the deepest interpenetrating capsule pair), a
//            frame penetrates when that depth exceeds the tolerance (holosoma: 0.01 m).
//            Duration = penetrating frames / T; depth = mean over the penetrating frames of their
//            depth (holosoma concatenates the per-frame maxima and takes their mean); max = the
//            largest depth of any frame (0 when nothing penetrates).
//   Foot sliding duration (holosoma `detect_foot_sliding`): per foot, its toe's horizontal
//            displacement since the previous frame ‖p_xy(t) − p_xy(t−1)‖ (0 at t = 0); the foot
//            slides at t when it is labelled in contact and that displacement exceeds
//            step_threshold (holosoma: 0.01 m per frame, 0.3 m/s at 30 fps). Duration = frames
//            on which some foot slides / frames on which some foot is in contact (NaN: none).
//   Contact preservation (holosoma `evaluate_terrain_contact_precision`, with the floor as the
//            terrain): over the frames with some foot labelled in contact, the fraction on which
//            every such foot's lowest sole point is within distance_threshold of the floor
//            (z − ground_z <= 0.02 m, holosoma's contact threshold; below the floor counts as
//            touching). NaN when no frame has a contact.
//   L1 diversity (BEAT2 / EMAGE `L1div`): per sequence X (T, D) of joint positions,
//            S = Σ_t Σ_d |X[t, d] − mean_t X[·, d]|; corpus L1div = Σ S / Σ T
//            (L1DiversityAccumulator). EMAGE feeds the 55 SMPL-X joints evaluated with zero
//            translation, i.e. (T, 165).
//
// All functions are thread-safe; the accumulator is a plain value (merge by addition).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace ikeer::retarget {

// PHUMA's "robot foot on the ground" height band (m).
inline constexpr double kSkatingHeightThreshold = 0.0025;

// G_MPJPE (m). `p_W_robot` and `p_W_target` hold the same T·K points in the same order (e.g.
// frame-major: [t · K + k]). Throws Error when the sizes differ or are 0, or a value is not
// finite.
double GlobalMpjpe(const std::vector<Eigen::Vector3d>& p_W_robot,
                   const std::vector<Eigen::Vector3d>& p_W_target);

// The same per keypoint: frame-major inputs of T · num_keypoints points; K values (m).
Eigen::VectorXd GlobalMpjpePerKeypoint(const std::vector<Eigen::Vector3d>& p_W_robot,
                                       const std::vector<Eigen::Vector3d>& p_W_target,
                                       int num_keypoints);

struct JointViolation {
  double max_rad = 0.0;             // largest v
  double mean_rad = 0.0;            // mean v over all T·N entries (0 inside the limits)
  double mean_violating_rad = 0.0;  // mean v over the violating entries (0 when none)
  double frame_fraction = 0.0;      // frames with any v > tolerance, over T
  int violating_frames = 0;
  int worst_joint = -1;  // column of max_rad; −1 when nothing is violated
};

// An overshoot up to this (rad) is rounding, not a violation.
inline constexpr double kJointViolationTolerance = 1e-9;

// q (T, N) rad; lower, upper: N values with lower <= upper. T = 0 gives all zeros. Throws
// Error for mismatched sizes, lower > upper, range_scale <= 0, tolerance < 0 or non-finite q.
JointViolation JointLimitViolation(const Eigen::MatrixXd& q, const Eigen::VectorXd& lower,
                                   const Eigen::VectorXd& upper, double range_scale = 1.0,
                                   double tolerance_rad = kJointViolationTolerance);

// Foot contact distance (m). p_W_points (T, 3P); point_contact: P column indices into
// human_contacts (T, F). NaN when no pair is in contact.
double FootContactDistance(const Eigen::MatrixXd& p_W_points, const std::vector<int>& point_contact,
                           const Eigen::MatrixXd& human_contacts, double ground_z = 0.0);

// Skating velocity (m/s) of the robot's foot points p_W_points (T, 3P) at fps. NaN when no point
// is ever on the ground (or T < 2). Throws Error for fps <= 0 or height_threshold <= 0.
double SkatingVelocity(const Eigen::MatrixXd& p_W_points, double fps, double ground_z = 0.0,
                       double height_threshold_m = kSkatingHeightThreshold);

// Mean jerk (m/s³) of the effector trajectories p_W_points (T, 3E) at fps. NaN when T < 4.
double Jerk(const Eigen::MatrixXd& p_W_points, double fps);

// holosoma's penetration tolerance and contact threshold, its per-frame sliding step (m).
inline constexpr double kPenetrationTolerance = 0.01;
inline constexpr double kContactPreservationDistance = 0.02;
inline constexpr double kSlidingStep = 0.01;

struct PenetrationSummary {
  double duration = 0.0;  // penetrating frames / T (0 for T = 0)
  int frames = 0;         // penetrating frames
  double depth_m = 0.0;   // mean depth over the penetrating frames; NaN when there are none
  double max_m = 0.0;     // largest depth of any frame, >= 0
};
// depth_m: per frame, the deepest penetration (m; <= 0 when nothing penetrates). Throws Error
// for a NaN depth or a negative tolerance.
PenetrationSummary SummarizePenetration(const std::vector<double>& depth_m,
                                        double tolerance_m = kPenetrationTolerance);

// p_W_toes (T, 3F): each foot's toe point; contacts (T, F): the feet's contact labels (> 0.5 in
// contact). Throws Error for mismatched sizes or step_threshold_m <= 0.
double FootSlidingDuration(const Eigen::MatrixXd& p_W_toes, const Eigen::MatrixXd& contacts,
                           double step_threshold_m = kSlidingStep);

// sole_z (T, F): each foot's lowest sole point height (m); contacts (T, F) as above.
double ContactPreservation(const Eigen::MatrixXd& sole_z, const Eigen::MatrixXd& contacts,
                           double distance_threshold_m = kContactPreservationDistance,
                           double ground_z = 0.0);

// S of one sequence X (T, D): Σ_t Σ_d |X[t, d] − mean_t X[·, d]| (0 for T = 0).
double L1DiversitySum(const Eigen::MatrixXd& X);

// Corpus L1div = Σ S / Σ T over the sequences added.
class L1DiversityAccumulator {
 public:
  void Add(const Eigen::MatrixXd& X);
  void Merge(const L1DiversityAccumulator& other);
  // NaN when no frame was added.
  double Corpus() const;
  int64_t frames() const { return frames_; }

 private:
  double sum_ = 0.0;
  int64_t frames_ = 0;
};

}  // namespace ikeer::retarget
