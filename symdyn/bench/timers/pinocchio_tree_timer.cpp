// Times Pinocchio's C++ algorithms on a kinematic tree (no Python): nanoseconds per call.
// The one C++ timer of symdyn bench: a chain is a tree (the manipulators' bench runs it
// with --only on their seven functions), so the heavy headers are compiled once for both.
//
// Built by `symdyn bench` against the headers and library of the PyPI wheel (`pin`, with
// `cmeel-eigen` for Eigen's headers), with the same code flags as the C timer of the
// generated code (symdyn/bench/timer_build.py).  The model is the one Pinocchio's own URDF
// parser builds (`pinocchio.buildModelFromUrdf(path, JointModelFreeFlyer())` in Python) or,
// for a manipulator, the one symdyn builds from its joint frames
// (symdyn/numeric/pinocchio_model.py), handed over as a text file of its joints
// (Pinocchio's joint type, parent, placement, inertia), frames and armature
// (symdyn/bench/pinocchio_timer.py, `model_text`), so that the joint types and frames are
// Pinocchio's own; the timer prints rnea's sum at the timed state ("check"), which
// symdyn bench compares with Pinocchio's from Python.  (Not Pinocchio's own text
// archive: Boost.Serialization of a Model takes longer to compile than everything else.)
//
//   joints                                  (the universe excluded)
//   per joint: type parent R00 ... R22 p0 p1 p2 mass c0 c1 c2 I00 ... I22 [axis0 axis1 axis2]
//   frames                                  (the universe excluded)
//   per frame: name type parent_joint parent_frame R00 ... R22 p0 p1 p2
//   armature_1 ... armature_nv
//   g0 g1 g2
// type: Pinocchio's short name (JointModelFreeFlyer, JointModelRX, ..., the unaligned ones
// with their axis); frame type: 0 OP_FRAME, 1 JOINT, 2 FIXED_JOINT, 3 BODY, 4 SENSOR.
//
// Usage: ./pinocchio_tree_timer MODEL_FILE ITERATIONS FIRST_JOINT_INDEX [OPTION...] FRAME...
// FIRST_JOINT_INDEX is the first q entry that is a joint position (7 on a free flyer):
// the loop nudges those entries only, so the quaternion stays a unit one.  Options:
//   --time KEY            also time KEY: C (computeCoriolisMatrix), centroidal_map
//                         (computeCentroidalMap), dtau (computeRNEADerivatives), dfd
//                         (computeABADerivatives)
//   --only KEY            given once or more: time only the keys of --only (any key
//                         below or of --time; the contact sets as asked)
//   --contact NAME SET    time constraintDynamics (initConstraintDynamics once) on the
//                         contact set SET ("FRAME,FRAME:6d,...", LOCAL, mu = 0), as NAME
//   --impulse NAME SET    the same for impulseDynamics (restitution 0)
//   --contact-derivatives NAME SET
//                         the same for constraintDynamics followed by
//                         computeConstraintDynamicsDerivatives
// Prints one "key ns" line per algorithm, best of 5 runs (the loop of timing.h):
//   tau  rnea                           M    crba
//   fd   aba                            h    nonLinearEffects
//   g    computeGeneralizedGravity      fk   framesForwardKinematics
//   jacobian_local / jacobian_world     computeJointJacobians + getFrameJacobian of each
//                                       named frame (LOCAL / LOCAL_WORLD_ALIGNED)
//   computeFrameJacobian                computeFrameJacobian of each frame (LOCAL)
//   drift_local / drift_world           forwardKinematics(q, v, 0) + the classical
//                                       acceleration of each frame
//   com  centerOfMass                   com_jacobian  jacobianCenterOfMass
//   and the keys the options ask for.  The state: q = integrate(neutral, step) with
// step_i = 0.1 (i mod 7 + 1), v_i = 0.2 - 0.05 (i mod 9), a_i = tau_i = 0.3 (c_timer.c and
// symdyn/bench/pinocchio_timer.py `state_pattern` make the same one).
//
// Compiled with -DSYMDYN_TIMER_WITHOUT_CONTACTS (symdyn/bench/pinocchio_timer.py
// `build_timer(contacts=False)`, where no contact set is timed), the contact algorithms
// (constraintDynamics, impulseDynamics, computeConstraintDynamicsDerivatives) are left
// out: their templates are much of the build; --contact, --impulse and
// --contact-derivatives are then refused (exit 2).
//
// Compiled with -DSYMDYN_TIMER_WHEEL_INSTANTIATIONS (symdyn/bench/pinocchio_timer.py,
// SYMDYN_PINOCCHIO_INSTANTIATIONS=wheel), the algorithms are called on Eigen::Ref views of
// the state (Input below), the argument types of the wheel's explicit instantiations
// (PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION): crba, aba and the others that plain VectorXd
// arguments instantiate here then run the wheel's compiled code too, as rnea,
// nonLinearEffects, computeGeneralizedGravity, computeCoriolisMatrix, the RNEA and ABA
// derivatives always do (their public functions forward to instantiated ones on Refs);
// the build instantiates far fewer templates.  Without it, Input is a plain reference:
// the calls are those of plain VectorXd arguments.
#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/aba-derivatives.hpp>
#include <pinocchio/algorithm/center-of-mass.hpp>
#include <pinocchio/algorithm/centroidal.hpp>
#ifndef SYMDYN_TIMER_WITHOUT_CONTACTS
#include <pinocchio/algorithm/constrained-dynamics.hpp>
#include <pinocchio/algorithm/constrained-dynamics-derivatives.hpp>
#endif
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/frames.hpp>
#ifndef SYMDYN_TIMER_WITHOUT_CONTACTS
#include <pinocchio/algorithm/impulse-dynamics.hpp>
#endif
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/algorithm/rnea-derivatives.hpp>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "timing.h"

#ifndef SYMDYN_TIMER_WITHOUT_CONTACTS
typedef PINOCCHIO_STD_VECTOR_WITH_EIGEN_ALLOCATOR(pinocchio::RigidConstraintModel) Constraints;
typedef PINOCCHIO_STD_VECTOR_WITH_EIGEN_ALLOCATOR(pinocchio::RigidConstraintData) ConstraintDatas;
#endif

template <typename Call>
static double best_ns(long iterations, Eigen::VectorXd &q, int first, Call call)
{
    const long joints = q.size() - first;
    double best;
    SYMDYN_BEST_NS(best, iterations, 1, if (joints > 0) q[first + symdyn_k % joints] += 1e-9,
                   call());
    return best;
}

static pinocchio::SE3 read_placement(std::istream &file)
{
    Eigen::Matrix3d rotation;
    Eigen::Vector3d offset;
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) file >> rotation(r, c);
    for (int r = 0; r < 3; ++r) file >> offset(r);
    return pinocchio::SE3(rotation, offset);
}

static bool add_joint(pinocchio::Model &model, const std::string &type, int parent,
                      const pinocchio::SE3 &placement, const Eigen::Vector3d &axis,
                      const std::string &name)
{
    using namespace pinocchio;
    if (type == "JointModelFreeFlyer") model.addJoint(parent, JointModelFreeFlyer(), placement, name);
    else if (type == "JointModelPlanar") model.addJoint(parent, JointModelPlanar(), placement, name);
    else if (type == "JointModelRX") model.addJoint(parent, JointModelRX(), placement, name);
    else if (type == "JointModelRY") model.addJoint(parent, JointModelRY(), placement, name);
    else if (type == "JointModelRZ") model.addJoint(parent, JointModelRZ(), placement, name);
    else if (type == "JointModelRevoluteUnaligned")
        model.addJoint(parent, JointModelRevoluteUnaligned(axis), placement, name);
    else if (type == "JointModelRUBX") model.addJoint(parent, JointModelRUBX(), placement, name);
    else if (type == "JointModelRUBY") model.addJoint(parent, JointModelRUBY(), placement, name);
    else if (type == "JointModelRUBZ") model.addJoint(parent, JointModelRUBZ(), placement, name);
    else if (type == "JointModelRevoluteUnboundedUnaligned")
        model.addJoint(parent, JointModelRevoluteUnboundedUnaligned(axis), placement, name);
    else if (type == "JointModelPX") model.addJoint(parent, JointModelPX(), placement, name);
    else if (type == "JointModelPY") model.addJoint(parent, JointModelPY(), placement, name);
    else if (type == "JointModelPZ") model.addJoint(parent, JointModelPZ(), placement, name);
    else if (type == "JointModelPrismaticUnaligned")
        model.addJoint(parent, JointModelPrismaticUnaligned(axis), placement, name);
    else {
        std::cerr << "joint type " << type << " is not supported by the timer\n";
        return false;
    }
    return true;
}

// The model file of symdyn/bench/tree.py (the header above); false if malformed.
static bool read_model(const char *path, pinocchio::Model &model)
{
    std::ifstream file(path);
    int joints = 0, frames = 0;
    file >> joints;
    for (int j = 1; j <= joints && file; ++j) {
        std::string type;
        int parent = 0;
        file >> type >> parent;
        const pinocchio::SE3 placement = read_placement(file);
        double mass;
        Eigen::Vector3d com, axis = Eigen::Vector3d::UnitZ();
        Eigen::Matrix3d inertia;
        file >> mass;
        for (int r = 0; r < 3; ++r) file >> com(r);
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c) file >> inertia(r, c);
        if (type.find("Unaligned") != std::string::npos)
            for (int r = 0; r < 3; ++r) file >> axis(r);
        if (!add_joint(model, type, parent, placement, axis, "joint" + std::to_string(j)))
            return false;
        model.inertias[j] = pinocchio::Inertia(mass, com, inertia);
    }
    file >> frames;
    for (int f = 0; f < frames && file; ++f) {
        std::string name;
        int type = 0, joint = 0, parent = 0;
        file >> name >> type >> joint >> parent;
        const pinocchio::SE3 placement = read_placement(file);
        const pinocchio::FrameType types[] = {pinocchio::OP_FRAME, pinocchio::JOINT,
                                              pinocchio::FIXED_JOINT, pinocchio::BODY,
                                              pinocchio::SENSOR};
        if (type < 0 || type > 4) return false;
        model.addFrame(pinocchio::Frame(name, (pinocchio::JointIndex)joint,
                                        (pinocchio::FrameIndex)parent, placement, types[type]),
                       false);
    }
    for (int i = 0; i < model.nv && file; ++i) file >> model.armature[i];
    Eigen::Vector3d gravity;
    for (int r = 0; r < 3; ++r) file >> gravity(r);
    model.gravity.linear(gravity);
    return (bool)file;
}

static bool frame_of(const pinocchio::Model &model, const std::string &name,
                     pinocchio::FrameIndex &frame)
{
    if (!model.existFrame(name)) {
        std::cerr << "no frame named " << name << "\n";
        return false;
    }
    frame = model.getFrameId(name);
    return true;
}

#ifndef SYMDYN_TIMER_WITHOUT_CONTACTS
// The contacts of "FRAME,FRAME:6d,...": LOCAL, on the frame's parent joint at its placement.
static bool contacts_of(const pinocchio::Model &model, const std::string &text,
                        Constraints &contacts)
{
    std::stringstream items(text);
    std::string item;
    while (std::getline(items, item, ',')) {
        std::string name = item, kind = "3d";
        const std::size_t colon = item.find(':');
        if (colon != std::string::npos) {
            name = item.substr(0, colon);
            kind = item.substr(colon + 1);
        }
        pinocchio::FrameIndex index;
        if (!frame_of(model, name, index)) return false;
        if (kind != "3d" && kind != "6d") {
            std::cerr << "contact " << item << ": expected NAME, NAME:3d or NAME:6d\n";
            return false;
        }
        const pinocchio::Frame &frame = model.frames[index];
        contacts.push_back(pinocchio::RigidConstraintModel(
            kind == "6d" ? pinocchio::CONTACT_6D : pinocchio::CONTACT_3D, model,
            frame.parentJoint, frame.placement, pinocchio::LOCAL));
    }
    return true;
}
#endif

int main(int argc, char **argv)
{
    if (argc < 4) {
        std::cerr << "usage: pinocchio_tree_timer MODEL_FILE ITERATIONS FIRST [OPTION...] "
                     "FRAME...\n";
        return 2;
    }
    pinocchio::Model model;
    if (!read_model(argv[1], model)) {
        std::cerr << "cannot read the model file " << argv[1] << "\n";
        return 2;
    }
    const long iterations = std::atol(argv[2]);
    const int first = std::atoi(argv[3]);
    std::vector<pinocchio::FrameIndex> frames;
    std::set<std::string> extra, only;
#ifndef SYMDYN_TIMER_WITHOUT_CONTACTS
    std::vector<std::pair<std::string, Constraints>> contact_sets, impulse_sets,
        derivative_sets;
#endif
    for (int k = 4; k < argc; ++k) {
        const std::string word = argv[k];
        if ((word == "--time" || word == "--only") && k + 1 < argc) {
            (word == "--time" ? extra : only).insert(argv[++k]);
        } else if ((word == "--contact" || word == "--impulse"
                    || word == "--contact-derivatives") && k + 2 < argc) {
#ifdef SYMDYN_TIMER_WITHOUT_CONTACTS
            std::cerr << word << ": this timer is built without the contact algorithms "
                                 "(SYMDYN_TIMER_WITHOUT_CONTACTS)\n";
            return 2;
#else
            Constraints contacts;
            if (!contacts_of(model, argv[k + 2], contacts)) return 2;
            (word == "--contact" ? contact_sets : word == "--impulse" ? impulse_sets
                                                                      : derivative_sets)
                .emplace_back(argv[k + 1], contacts);
            k += 2;
#endif
        } else {
            pinocchio::FrameIndex frame;
            if (!frame_of(model, word, frame)) return 2;
            frames.push_back(frame);
        }
    }
    pinocchio::Data data(model);
    const int nv = model.nv;
    Eigen::VectorXd step(nv), v(nv), a(nv), tau(nv), zero = Eigen::VectorXd::Zero(nv);
    for (int i = 0; i < nv; ++i) {
        step[i] = 0.1 * (i % 7 + 1);
        v[i] = 0.2 - 0.05 * (i % 9);
        a[i] = 0.3;
        tau[i] = 0.3;
    }
    Eigen::VectorXd q = pinocchio::integrate(model, pinocchio::neutral(model), step);
#ifdef SYMDYN_TIMER_WHEEL_INSTANTIATIONS
    typedef Eigen::Ref<const Eigen::VectorXd> Input;     // views: q is nudged in place
#else
    typedef const Eigen::VectorXd &Input;
#endif
    Input q_in(q), v_in(v), a_in(a), tau_in(tau), zero_in(zero);
    pinocchio::Data::Matrix6x jacobian = pinocchio::Data::Matrix6x::Zero(6, nv);
    auto frame_jacobians = [&](pinocchio::ReferenceFrame reference) {
        pinocchio::computeJointJacobians(model, data, q_in);
        double total = 0;
        for (auto frame : frames) {
            jacobian.setZero();
            pinocchio::getFrameJacobian(model, data, frame, reference, jacobian);
            total += jacobian(0, nv - 1);
        }
        return total;
    };
    auto drifts = [&](pinocchio::ReferenceFrame reference) {
        pinocchio::forwardKinematics(model, data, q_in, v_in, zero_in);
        double total = 0;
        for (auto frame : frames)
            total += pinocchio::getFrameClassicalAcceleration(model, data, frame,
                                                              reference).linear()[0];
        return total;
    };
    std::printf("check %.17g\n", pinocchio::rnea(model, data, q_in, v_in, a_in).sum());
    // a key of the base set (optional false) or of --time (true); with --only, its keys
    auto timed = [&](const char *key, bool optional, auto call) {
        const bool wanted = only.empty() ? !optional || extra.count(key) : only.count(key);
        if (wanted) std::printf("%s %.2f\n", key, best_ns(iterations, q, first, call));
    };
    timed("tau", false, [&] {
        return pinocchio::rnea(model, data, q_in, v_in, a_in)[0]; });
    timed("M", false, [&] {
        return pinocchio::crba(model, data, q_in)(0, 0); });
    timed("fd", false, [&] {
        return pinocchio::aba(model, data, q_in, v_in, tau_in)[0]; });
    timed("h", false, [&] {
        return pinocchio::nonLinearEffects(model, data, q_in, v_in)[0]; });
    timed("g", false, [&] {
        return pinocchio::computeGeneralizedGravity(model, data, q_in)[0]; });
    timed("fk", false, [&] {
        pinocchio::framesForwardKinematics(model, data, q_in);
        return data.oMf.back().translation()[0]; });
    timed("jacobian_local", false, [&] {
        return frame_jacobians(pinocchio::LOCAL); });
    timed("jacobian_world", false, [&] {
        return frame_jacobians(pinocchio::LOCAL_WORLD_ALIGNED); });
    timed("computeFrameJacobian", false, [&] {
        double total = 0;
        for (auto frame : frames) {
            jacobian.setZero();
            pinocchio::computeFrameJacobian(model, data, q_in, frame, pinocchio::LOCAL,
                                            jacobian);
            total += jacobian(0, nv - 1);
        }
        return total; });
    timed("drift_local", false, [&] {
        return drifts(pinocchio::LOCAL); });
    timed("drift_world", false, [&] {
        return drifts(pinocchio::LOCAL_WORLD_ALIGNED); });
    timed("com", false, [&] {
        return pinocchio::centerOfMass(model, data, q_in)[0]; });
    timed("com_jacobian", false, [&] {
        return pinocchio::jacobianCenterOfMass(model, data, q_in)(0, 0); });
    timed("C", true, [&] {
        return pinocchio::computeCoriolisMatrix(model, data, q_in, v_in)(0, 0); });
    timed("centroidal_map", true, [&] {
        return pinocchio::computeCentroidalMap(model, data, q_in)(0, nv - 1); });
    timed("dtau", true, [&] {
        pinocchio::computeRNEADerivatives(model, data, q_in, v_in, a_in);
        return data.dtau_dq(0, 0) + data.dtau_dv(0, 0); });
    timed("dfd", true, [&] {
        pinocchio::computeABADerivatives(model, data, q_in, v_in, tau_in);
        return data.ddq_dq(0, 0) + data.ddq_dv(0, 0) + data.Minv(0, 0); });
#ifndef SYMDYN_TIMER_WITHOUT_CONTACTS
    // each contact set: initConstraintDynamics once, then the timed call per state
    pinocchio::ProximalSettings settings(1e-12, 1e-12, 0.0, 1);   // mu = 0: one solve
    enum Timed { CONTACT, IMPULSE, DERIVATIVES };
    auto time_sets = [&](std::vector<std::pair<std::string, Constraints>> &sets, Timed timed) {
        for (auto &named : sets) {
            ConstraintDatas datas;
            for (const auto &contact : named.second) datas.push_back(contact.createData());
            pinocchio::initConstraintDynamics(model, data, named.second, datas);
            std::printf("%s %.2f\n", named.first.c_str(), best_ns(iterations, q, first, [&] {
                if (timed == IMPULSE) {
                    pinocchio::impulseDynamics(model, data, q_in, v_in, named.second, datas,
                                               0.0, settings);
                    return data.dq_after[0] + data.impulse_c[0];
                }
                pinocchio::constraintDynamics(model, data, q_in, v_in, tau_in, named.second,
                                              datas, settings);
                if (timed == DERIVATIVES) {
                    pinocchio::computeConstraintDynamicsDerivatives(model, data, named.second,
                                                                    datas, settings);
                    return data.ddq_dq(0, 0) + data.dlambda_dq(0, 0) + data.dlambda_dtau(0, 0);
                }
                return data.ddq[0] + data.lambda_c[0]; }));
        }
    };
    time_sets(contact_sets, CONTACT);
    time_sets(impulse_sets, IMPULSE);
    time_sets(derivative_sets, DERIVATIVES);
#endif
    return 0;
}
