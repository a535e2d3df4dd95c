// Times Pinocchio's C++ algorithms (no Python): nanoseconds per call.
//
// Built by `symdyn bench` against the headers and library of the PyPI wheel (`pin`, with
// `cmeel-eigen` for Eigen's headers).  The model comes from a text file that symdyn writes
// from the same DH table as the generated code (symdyn/pinocchio_timer.py):
//
//   dof
//   per joint: kind(R|P) parent R00 R01 ... R22 p0 p1 p2 mass c0 c1 c2 I00 I01 ... I22
//   armature_1 ... armature_n
//   g0 g1 g2
//
// Usage: ./pinocchio_timer MODEL_FILE ITERATIONS
// Prints one "function ns" line per function (tau = rnea, M = crba, C =
// computeCoriolisMatrix, g = computeGeneralizedGravity, fd = aba, dtau =
// computeRNEADerivatives, dfd = computeABADerivatives), best of 5 runs (the loop of
// timing.h, shared with c_timer.c), with the same state pattern as c_timer.c.
#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/aba-derivatives.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/algorithm/rnea-derivatives.hpp>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <string>

#include "timing.h"

static pinocchio::Model read_model(const char *path)
{
    std::ifstream file(path);
    if (!file) {
        std::cerr << "cannot read " << path << "\n";
        std::exit(2);
    }
    int dof = 0;
    file >> dof;
    pinocchio::Model model;
    for (int i = 0; i < dof; ++i) {
        std::string kind;
        unsigned long parent;
        Eigen::Matrix3d rotation, inertia;
        Eigen::Vector3d offset, com;
        double mass;
        file >> kind >> parent;
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c) file >> rotation(r, c);
        for (int r = 0; r < 3; ++r) file >> offset(r);
        file >> mass;
        for (int r = 0; r < 3; ++r) file >> com(r);
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c) file >> inertia(r, c);
        pinocchio::SE3 placement(rotation, offset);
        pinocchio::JointIndex joint;
        if (kind == "P")
            joint = model.addJoint(parent, pinocchio::JointModelPZ(), placement,
                                   "joint" + std::to_string(i + 1));
        else
            joint = model.addJoint(parent, pinocchio::JointModelRZ(), placement,
                                   "joint" + std::to_string(i + 1));
        model.appendBodyToJoint(joint, pinocchio::Inertia(mass, com, inertia),
                                pinocchio::SE3::Identity());
    }
    for (int i = 0; i < dof; ++i) file >> model.armature(i);
    Eigen::Vector3d gravity;
    for (int r = 0; r < 3; ++r) file >> gravity(r);
    model.gravity.linear(gravity);
    if (!file) {
        std::cerr << "malformed model file " << path << "\n";
        std::exit(2);
    }
    return model;
}

template <typename Call>
static double best_ns(long iterations, Eigen::VectorXd &q, Call call)
{
    double best;
    SYMDYN_BEST_NS(best, iterations, 1, q[symdyn_k % q.size()] += 1e-9, call());
    return best;
}

int main(int argc, char **argv)
{
    if (argc < 3) {
        std::cerr << "usage: pinocchio_timer MODEL_FILE ITERATIONS\n";
        return 2;
    }
    pinocchio::Model model = read_model(argv[1]);
    long iterations = std::atol(argv[2]);
    pinocchio::Data data(model);
    const int n = model.nv;
    Eigen::VectorXd q(n), dq(n), ddq(n);
    for (int i = 0; i < n; ++i) {
        q[i] = 0.1 * (i + 1);
        dq[i] = 0.2 - 0.05 * i;
        ddq[i] = 0.3;
    }
    std::printf("tau %.2f\n", best_ns(iterations, q, [&] {
        return pinocchio::rnea(model, data, q, dq, ddq)[0]; }));
    std::printf("M %.2f\n", best_ns(iterations, q, [&] {
        return pinocchio::crba(model, data, q)(0, 0); }));
    std::printf("C %.2f\n", best_ns(iterations, q, [&] {
        return pinocchio::computeCoriolisMatrix(model, data, q, dq)(0, 0); }));
    std::printf("g %.2f\n", best_ns(iterations, q, [&] {
        return pinocchio::computeGeneralizedGravity(model, data, q)[0]; }));
    std::printf("fd %.2f\n", best_ns(iterations, q, [&] {
        return pinocchio::aba(model, data, q, dq, ddq)[0]; }));
    std::printf("dtau %.2f\n", best_ns(iterations, q, [&] {
        pinocchio::computeRNEADerivatives(model, data, q, dq, ddq);
        return data.dtau_dq(0, 0) + data.dtau_dv(0, 0); }));
    std::printf("dfd %.2f\n", best_ns(iterations, q, [&] {
        pinocchio::computeABADerivatives(model, data, q, dq, ddq);
        return data.ddq_dq(0, 0) + data.ddq_dv(0, 0) + data.Minv(0, 0); }));
    return 0;
}
