// Times Pinocchio's C++ algorithms on a kinematic tree (no Python): nanoseconds per call.
//
// Built by `symdyn bench` against the headers and library of the PyPI wheel (`pin`, with
// `cmeel-eigen` for Eigen's headers), with the same code flags as the C timer of the
// generated code (symdyn/bench/timer_build.py).  The model is the one Pinocchio's own URDF
// parser builds (`pinocchio.buildModelFromUrdf(path, JointModelFreeFlyer())` in Python),
// handed over as Pinocchio's text archive (`model.saveToText`), so that the joint types and
// frames are Pinocchio's own (symdyn/bench/pinocchio_timer.py).
//
// Usage: ./pinocchio_tree_timer MODEL_ARCHIVE ITERATIONS FIRST_JOINT_INDEX [OPTION...] FRAME...
// FIRST_JOINT_INDEX is the first q entry that is a joint position (7 on a free flyer):
// the loop nudges those entries only, so the quaternion stays a unit one.  Options:
//   --time KEY            also time KEY: centroidal_map (computeCentroidalMap), dtau
//                         (computeRNEADerivatives), dfd (computeABADerivatives)
//   --contact NAME SET    time constraintDynamics (initConstraintDynamics once) on the
//                         contact set SET ("FRAME,FRAME:6d,...", LOCAL, mu = 0), as NAME
//   --impulse NAME SET    the same for impulseDynamics (restitution 0)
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
//   and the keys the options ask for.
#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/aba-derivatives.hpp>
#include <pinocchio/algorithm/center-of-mass.hpp>
#include <pinocchio/algorithm/centroidal.hpp>
#include <pinocchio/algorithm/constrained-dynamics.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/impulse-dynamics.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/algorithm/rnea-derivatives.hpp>
#include <pinocchio/serialization.hpp>

#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "timing.h"

typedef PINOCCHIO_STD_VECTOR_WITH_EIGEN_ALLOCATOR(pinocchio::RigidConstraintModel) Constraints;
typedef PINOCCHIO_STD_VECTOR_WITH_EIGEN_ALLOCATOR(pinocchio::RigidConstraintData) ConstraintDatas;

template <typename Call>
static double best_ns(long iterations, Eigen::VectorXd &q, int first, Call call)
{
    const long joints = q.size() - first;
    double best;
    SYMDYN_BEST_NS(best, iterations, 1, if (joints > 0) q[first + symdyn_k % joints] += 1e-9,
                   call());
    return best;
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

int main(int argc, char **argv)
{
    if (argc < 4) {
        std::cerr << "usage: pinocchio_tree_timer MODEL_ARCHIVE ITERATIONS FIRST [OPTION...] "
                     "FRAME...\n";
        return 2;
    }
    pinocchio::Model model;
    try {
        model.loadFromText(argv[1]);
    } catch (const std::exception &error) {
        std::cerr << "cannot read the model archive " << argv[1] << ": " << error.what() << "\n";
        return 2;
    }
    const long iterations = std::atol(argv[2]);
    const int first = std::atoi(argv[3]);
    std::vector<pinocchio::FrameIndex> frames;
    std::set<std::string> extra;
    std::vector<std::pair<std::string, Constraints>> contact_sets, impulse_sets;
    for (int k = 4; k < argc; ++k) {
        const std::string word = argv[k];
        if (word == "--time" && k + 1 < argc) {
            extra.insert(argv[++k]);
        } else if ((word == "--contact" || word == "--impulse") && k + 2 < argc) {
            Constraints contacts;
            if (!contacts_of(model, argv[k + 2], contacts)) return 2;
            (word == "--contact" ? contact_sets : impulse_sets).emplace_back(argv[k + 1],
                                                                              contacts);
            k += 2;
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
    pinocchio::Data::Matrix6x jacobian = pinocchio::Data::Matrix6x::Zero(6, nv);
    auto frame_jacobians = [&](pinocchio::ReferenceFrame reference) {
        pinocchio::computeJointJacobians(model, data, q);
        double total = 0;
        for (auto frame : frames) {
            jacobian.setZero();
            pinocchio::getFrameJacobian(model, data, frame, reference, jacobian);
            total += jacobian(0, nv - 1);
        }
        return total;
    };
    auto drifts = [&](pinocchio::ReferenceFrame reference) {
        pinocchio::forwardKinematics(model, data, q, v, zero);
        double total = 0;
        for (auto frame : frames)
            total += pinocchio::getFrameClassicalAcceleration(model, data, frame,
                                                              reference).linear()[0];
        return total;
    };
    std::printf("tau %.2f\n", best_ns(iterations, q, first, [&] {
        return pinocchio::rnea(model, data, q, v, a)[0]; }));
    std::printf("M %.2f\n", best_ns(iterations, q, first, [&] {
        return pinocchio::crba(model, data, q)(0, 0); }));
    std::printf("fd %.2f\n", best_ns(iterations, q, first, [&] {
        return pinocchio::aba(model, data, q, v, tau)[0]; }));
    std::printf("h %.2f\n", best_ns(iterations, q, first, [&] {
        return pinocchio::nonLinearEffects(model, data, q, v)[0]; }));
    std::printf("g %.2f\n", best_ns(iterations, q, first, [&] {
        return pinocchio::computeGeneralizedGravity(model, data, q)[0]; }));
    std::printf("fk %.2f\n", best_ns(iterations, q, first, [&] {
        pinocchio::framesForwardKinematics(model, data, q);
        return data.oMf.back().translation()[0]; }));
    std::printf("jacobian_local %.2f\n", best_ns(iterations, q, first, [&] {
        return frame_jacobians(pinocchio::LOCAL); }));
    std::printf("jacobian_world %.2f\n", best_ns(iterations, q, first, [&] {
        return frame_jacobians(pinocchio::LOCAL_WORLD_ALIGNED); }));
    std::printf("computeFrameJacobian %.2f\n", best_ns(iterations, q, first, [&] {
        double total = 0;
        for (auto frame : frames) {
            jacobian.setZero();
            pinocchio::computeFrameJacobian(model, data, q, frame, pinocchio::LOCAL, jacobian);
            total += jacobian(0, nv - 1);
        }
        return total; }));
    std::printf("drift_local %.2f\n", best_ns(iterations, q, first, [&] {
        return drifts(pinocchio::LOCAL); }));
    std::printf("drift_world %.2f\n", best_ns(iterations, q, first, [&] {
        return drifts(pinocchio::LOCAL_WORLD_ALIGNED); }));
    std::printf("com %.2f\n", best_ns(iterations, q, first, [&] {
        return pinocchio::centerOfMass(model, data, q)[0]; }));
    std::printf("com_jacobian %.2f\n", best_ns(iterations, q, first, [&] {
        return pinocchio::jacobianCenterOfMass(model, data, q)(0, 0); }));
    if (extra.count("centroidal_map"))
        std::printf("centroidal_map %.2f\n", best_ns(iterations, q, first, [&] {
            return pinocchio::computeCentroidalMap(model, data, q)(0, nv - 1); }));
    if (extra.count("dtau"))
        std::printf("dtau %.2f\n", best_ns(iterations, q, first, [&] {
            pinocchio::computeRNEADerivatives(model, data, q, v, a);
            return data.dtau_dq(0, 0) + data.dtau_dv(0, 0); }));
    if (extra.count("dfd"))
        std::printf("dfd %.2f\n", best_ns(iterations, q, first, [&] {
            pinocchio::computeABADerivatives(model, data, q, v, tau);
            return data.ddq_dq(0, 0) + data.ddq_dv(0, 0) + data.Minv(0, 0); }));
    const pinocchio::ProximalSettings exact(1e-12, 1e-12, 0.0, 1);   // mu = 0: one solve
    for (auto &named : contact_sets) {
        ConstraintDatas datas;
        for (const auto &contact : named.second) datas.push_back(contact.createData());
        pinocchio::initConstraintDynamics(model, data, named.second, datas);
        pinocchio::ProximalSettings settings = exact;
        std::printf("%s %.2f\n", named.first.c_str(), best_ns(iterations, q, first, [&] {
            pinocchio::constraintDynamics(model, data, q, v, tau, named.second, datas,
                                          settings);
            return data.ddq[0] + data.lambda_c[0]; }));
    }
    for (auto &named : impulse_sets) {
        ConstraintDatas datas;
        for (const auto &contact : named.second) datas.push_back(contact.createData());
        pinocchio::initConstraintDynamics(model, data, named.second, datas);
        pinocchio::ProximalSettings settings = exact;
        std::printf("%s %.2f\n", named.first.c_str(), best_ns(iterations, q, first, [&] {
            pinocchio::impulseDynamics(model, data, q, v, named.second, datas, 0.0, settings);
            return data.dq_after[0] + data.impulse_c[0]; }));
    }
    return 0;
}
