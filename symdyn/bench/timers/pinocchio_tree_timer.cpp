// Times Pinocchio's C++ algorithms on a kinematic tree (no Python): nanoseconds per call.
//
// Built by `symdyn bench` against the headers and library of the PyPI wheel (`pin`, with
// `cmeel-eigen` for Eigen's headers).  The model is the one Pinocchio's own URDF parser
// builds (`pinocchio.buildModelFromUrdf(path, JointModelFreeFlyer())` in Python), handed
// over as Pinocchio's text archive (`model.saveToText`), so that the joint types and
// frames are Pinocchio's own (symdyn/bench/pinocchio_timer.py).
//
// Usage: ./pinocchio_tree_timer MODEL_ARCHIVE ITERATIONS FIRST_JOINT_INDEX FRAME...
// FIRST_JOINT_INDEX is the first q entry that is a joint position (7 on a free flyer):
// the loop nudges those entries only, so the quaternion stays a unit one.
// Prints one "key ns" line per algorithm, best of 5 runs:
//   tau  rnea                           M    crba
//   fd   aba                            h    nonLinearEffects
//   g    computeGeneralizedGravity      fk   framesForwardKinematics
//   jacobian_local / jacobian_world     computeJointJacobians + getFrameJacobian of each
//                                       named frame (LOCAL / LOCAL_WORLD_ALIGNED)
//   computeFrameJacobian                computeFrameJacobian of each frame (LOCAL)
//   drift_local / drift_world           forwardKinematics(q, v, 0) + the classical
//                                       acceleration of each frame
//   com  centerOfMass                   com_jacobian  jacobianCenterOfMass
#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/center-of-mass.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/serialization.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

static volatile double sink;

template <typename Call>
static double best_ns(long iterations, Eigen::VectorXd &q, int first, Call call)
{
    const long joints = q.size() - first;
    double best = 1e300;
    for (int repeat = 0; repeat < 5; ++repeat) {
        auto start = std::chrono::steady_clock::now();
        for (long k = 0; k < iterations; ++k) {
            if (joints > 0) q[first + k % joints] += 1e-9;
            sink = call();
        }
        auto stop = std::chrono::steady_clock::now();
        double ns = std::chrono::duration<double, std::nano>(stop - start).count()
                    / (double)iterations;
        if (ns < best) best = ns;
    }
    return best;
}

int main(int argc, char **argv)
{
    if (argc < 4) {
        std::cerr << "usage: pinocchio_tree_timer MODEL_ARCHIVE ITERATIONS FIRST FRAME...\n";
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
    for (int k = 4; k < argc; ++k) {
        if (!model.existFrame(argv[k])) {
            std::cerr << "no frame named " << argv[k] << "\n";
            return 2;
        }
        frames.push_back(model.getFrameId(argv[k]));
    }
    pinocchio::Data data(model);
    const int nv = model.nv;
    Eigen::VectorXd step(nv), v(nv), a(nv), zero = Eigen::VectorXd::Zero(nv);
    for (int i = 0; i < nv; ++i) {
        step[i] = 0.1 * (i % 7 + 1);
        v[i] = 0.2 - 0.05 * (i % 9);
        a[i] = 0.3;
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
        return pinocchio::aba(model, data, q, v, a)[0]; }));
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
    return 0;
}
