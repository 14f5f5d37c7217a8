#include "retarget/smplx_skeleton.h"

#include <string>
#include <utility>

#include "io/error.h"

namespace ikeer::retarget {
namespace {

struct JointRow {
  const char* name;
  int parent;
  double x, y, z;  // rest position, SMPL-X model frame (m)
};

// Generated from /work/shared/reference/smplx_skeleton.csv (the SMPL-X neutral mean-shape rest
// skeleton, zero betas; figures from huggingface/lerobot smpl_fk.py `_SKELETON_J`, Apache-2.0).
// The decimal strings are copied verbatim so the doubles are bit-identical to the CSV's.
// Row i is joint i.
constexpr JointRow kJoints[kSmplxNumJoints] = {
    {"pelvis", -1, 0.0031232605688273907, -0.3514074683189392, 0.012036550790071487},
    {"left_hip", 0, 0.06131265312433243, -0.4441709518432617, -0.013964635320007801},
    {"right_hip", 0, -0.06014421582221985, -0.4553154706954956, -0.009213820099830627},
    {"spine1", 0, 0.00036056205863133073, -0.2415168583393097, -0.015581080690026283},
    {"left_knee", 1, 0.11600811034440994, -0.8229243755340576, -0.02336069941520691},
    {"right_knee", 2, -0.10435417294502258, -0.8176955580711365, -0.026037702336907387},
    {"spine2", 3, 0.009808260947465897, -0.10966360569000244, -0.02152106538414955},
    {"left_ankle", 4, 0.07255466282367706, -1.2259838581085205, -0.05523664504289627},
    {"right_ankle", 5, -0.08893736451864243, -1.2284233570098877, -0.046229973435401917},
    {"spine3", 6, -0.0015221529174596071, -0.057428449392318726, 0.006925832014530897},
    {"left_foot", 7, 0.11981196701526642, -1.283981204032898, 0.06297968327999115},
    {"right_foot", 8, -0.12774977087974548, -1.2867517471313477, 0.07281902432441711},
    {"neck", 9, -0.01368661131709814, 0.10773860663175583, -0.024689510464668274},
    {"left_collar", 9, 0.04484200477600098, 0.027515273541212082, -0.0002946509048342705},
    {"right_collar", 9, -0.04921707883477211, 0.026910223066806793, -0.006474069785326719},
    {"head", 12, 0.011096873320639133, 0.2681904137134552, -0.003952245227992535},
    {"left_shoulder", 13, 0.16408103704452515, 0.08524329960346222, -0.015755590051412582},
    {"right_shoulder", 14, -0.15179482102394104, 0.08043467253446579, -0.019142597913742065},
    {"left_elbow", 16, 0.4182038903236389, 0.01309278141707182, -0.058214444667100906},
    {"right_elbow", 17, -0.4229443669319153, 0.04394219070672989, -0.04560968279838562},
    {"left_wrist", 18, 0.6701906323432922, 0.03631401062011719, -0.06068652495741844},
    {"right_wrist", 19, -0.6722118258476257, 0.03940964490175247, -0.06093486770987511},
    {"jaw", 15, -0.004667762666940689, 0.2676706910133362, -0.009591402485966682},
    {"left_eye_smplhf", 15, 0.03159928321838379, 0.31083211302757263, 0.062195174396038055},
    {"right_eye_smplhf", 15, -0.031599875539541245, 0.3108319342136383, 0.0621943436563015},
    {"left_index1", 20, 0.7720924615859985, 0.02762586995959282, -0.04133538901805878},
    {"left_index2", 25, 0.8040408492088318, 0.02984413132071495, -0.03832494467496872},
    {"left_index3", 26, 0.8265857696533203, 0.027494050562381744, -0.03827037289738655},
    {"left_middle1", 20, 0.7795881628990173, 0.029986342415213585, -0.06466733664274216},
    {"left_middle2", 28, 0.8101993799209595, 0.030793743208050728, -0.0686899945139885},
    {"left_middle3", 29, 0.8337147831916809, 0.028784994035959244, -0.07280422002077103},
    {"left_pinky1", 20, 0.7542374730110168, 0.02177468128502369, -0.10443613678216934},
    {"left_pinky2", 31, 0.7697082161903381, 0.020643100142478943, -0.11643557250499725},
    {"left_pinky3", 32, 0.7852417230606079, 0.018978532403707504, -0.12765252590179443},
    {"left_ring1", 20, 0.767634928226471, 0.02704637683928013, -0.08803117275238037},
    {"left_ring2", 34, 0.7956817150115967, 0.028531836345791817, -0.09329714626073837},
    {"left_ring3", 35, 0.8185034990310669, 0.02707355096936226, -0.1003914326429367},
    {"left_thumb1", 20, 0.7108263969421387, 0.01833728514611721, -0.03507564589381218},
    {"left_thumb2", 37, 0.7278420925140381, 0.01931309886276722, -0.010097505524754524},
    {"left_thumb3", 38, 0.7483652234077454, 0.01415354385972023, 0.005425570998340845},
    {"right_index1", 21, -0.7720924019813538, 0.027626780793070793, -0.041334930807352066},
    {"right_index2", 40, -0.8040405511856079, 0.029844673350453377, -0.03832409530878067},
    {"right_index3", 41, -0.8265854716300964, 0.027495287358760834, -0.03826868534088135},
    {"right_middle1", 21, -0.7795882225036621, 0.029987698420882225, -0.0646686926484108},
    {"right_middle2", 43, -0.8101993799209595, 0.030795171856880188, -0.06869153678417206},
    {"right_middle3", 44, -0.8337149024009705, 0.02878585271537304, -0.07280556112527847},
    {"right_pinky1", 21, -0.7542385458946228, 0.021775206550955772, -0.10443780571222305},
    {"right_pinky2", 46, -0.7697089910507202, 0.02064313367009163, -0.11643654853105545},
    {"right_pinky3", 47, -0.7852423787117004, 0.01897839829325676, -0.1276528388261795},
    {"right_ring1", 21, -0.7676352858543396, 0.02704770304262638, -0.08803359419107437},
    {"right_ring2", 49, -0.7956817150115967, 0.028532907366752625, -0.093299500644207},
    {"right_ring3", 50, -0.818503737449646, 0.027074117213487625, -0.10039224475622177},
    {"right_thumb1", 21, -0.7108249664306641, 0.018335221335291862, -0.035073522478342056},
    {"right_thumb2", 52, -0.7278403043746948, 0.019311318174004555, -0.01009594276547432},
    {"right_thumb3", 53, -0.7483659386634827, 0.014154116623103619, 0.005425604991614819},
};

int CheckJoint(int j) {
  if (j < 0 || j >= kSmplxNumJoints) {
    throw Error("SMPL-X skeleton: joint index " + std::to_string(j) + " outside [0, 55)");
  }
  return j;
}

}  // namespace

int SmplxSkeleton::Checked(int j) { return CheckJoint(j); }

std::string_view SmplxJointName(int j) { return kJoints[CheckJoint(j)].name; }

int SmplxParent(int j) { return kJoints[CheckJoint(j)].parent; }

int SmplxJointIndex(std::string_view name) {
  for (int j = 0; j < kSmplxNumJoints; ++j) {
    if (name == kJoints[j].name) return j;
  }
  throw Error("SMPL-X skeleton: no joint named '" + std::string(name) + "'");
}

const SmplxSkeleton& SmplxSkeleton::Neutral() {
  static const SmplxSkeleton* const kNeutral = [] {
    RestJoints J_S;
    for (int j = 0; j < kSmplxNumJoints; ++j) {
      J_S[j] = Eigen::Vector3d(kJoints[j].x, kJoints[j].y, kJoints[j].z);
    }
    return new SmplxSkeleton(J_S, "neutral mean shape (smplx_skeleton.csv)");
  }();
  return *kNeutral;
}

SmplxSkeleton::SmplxSkeleton(const RestJoints& J_S, std::string source)
    : J_S_(J_S), source_(std::move(source)) {
  for (int j = 0; j < kSmplxNumJoints; ++j) {
    if (!J_S_[j].allFinite()) {
      throw Error("SMPL-X skeleton from " + source_ + ": rest joint " + std::to_string(j) + " (" +
                  kJoints[j].name + ") is not finite");
    }
    const int parent = kJoints[j].parent;
    offset_S_[j] = parent < 0 ? J_S_[j] : Eigen::Vector3d(J_S_[j] - J_S_[parent]);
  }
}

}  // namespace ikeer::retarget
