#pragma once
// Particle configurations shared by the neighbour tests: random (dilute and dense, overlapping),
// a compressed lattice, polydisperse, sheared and triclinic cells, and cells so small that the
// linked cells have fewer than 3 bins per direction.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "powdem/cell/periodic_cell.hpp"
#include "powdem/core/types.hpp"

namespace powdem_test {

using powdem::Matrix3;
using powdem::PeriodicCell;
using powdem::Vector3;

template <class T>
struct Scene {
    std::string name;
    PeriodicCell<T> cell;
    std::vector<Vector3<T>> positions;
    std::vector<T> radii;

    std::span<const Vector3<T>> x() const { return positions; }
    std::span<const T> r() const { return radii; }
};

// Shape of the cell with unit determinant; scaled to the volume the relative density asks for.
inline Matrix3<double> cube_shape() { return Matrix3<double>::Identity(); }

inline Matrix3<double> sheared_shape(double gamma) {
    Matrix3<double> h = Matrix3<double>::Identity();
    h(0, 1) = gamma;  // simple shear of the x faces along y
    return h;
}

inline Matrix3<double> triclinic_shape() {
    Matrix3<double> h;
    h << 1.0, 0.30, 0.20, 0.05, 1.0, 0.25, -0.10, 0.15, 1.0;
    return h / std::cbrt(h.determinant());
}

inline Matrix3<double> elongated_shape(double aspect) {
    // Short along x, so x has few bins while y and z have many.
    Matrix3<double> h = Matrix3<double>::Identity();
    h(0, 0) = 1.0 / aspect;
    h(1, 1) = std::sqrt(aspect);
    h(2, 2) = std::sqrt(aspect);
    return h;
}

// n spheres with radii uniform in [r_min, r_max] at uniformly random positions (overlaps of any
// depth at high density), in a cell of the given shape sized to relative density D (docs/theory.md
// section 6: solid volume over cell volume).
template <class T>
Scene<T> random_scene(std::string name, std::uint32_t seed, std::size_t n, double density, double r_min,
                      double r_max, const Matrix3<double>& shape) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> radius(r_min, r_max);
    std::vector<T> radii(n);
    double solid = 0.0;
    for (T& r : radii) {
        r = static_cast<T>(radius(rng));
        solid += 4.0 / 3.0 * std::numbers::pi * std::pow(static_cast<double>(r), 3);
    }
    const double scale = std::cbrt(solid / density / shape.determinant());
    PeriodicCell<T> cell((shape * scale).cast<T>().eval());
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    std::vector<Vector3<T>> positions(n);
    for (auto& x : positions) x = cell.to_cartesian(Vector3<T>(T(unit(rng)), T(unit(rng)), T(unit(rng))));
    return {std::move(name), cell, std::move(positions), std::move(radii)};
}

// An fcc lattice of unit spheres compressed affinely to relative density D (at D = 0.95 the
// overlap is h/R = 2 (1 - (0.7405 / 0.95)^(1/3)) = 0.16) and shaken by `jitter` radii, with
// particle indices shuffled so that index order says nothing about position.
template <class T>
Scene<T> fcc_scene(std::string name, std::uint32_t seed, int cells_per_edge, double density, double jitter) {
    const double fcc_density = std::numbers::pi / (3.0 * std::sqrt(2.0));
    const double touching_edge = 2.0 * std::sqrt(2.0);  // cube edge of the fcc cell, unit radii
    const double edge = touching_edge * std::cbrt(fcc_density / density);
    const double basis[4][3] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
    std::vector<Vector3<T>> positions;
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> shake(-jitter, jitter);
    for (int a = 0; a < cells_per_edge; ++a)
        for (int b = 0; b < cells_per_edge; ++b)
            for (int c = 0; c < cells_per_edge; ++c)
                for (const auto& s : basis) {
                    positions.emplace_back(T((a + s[0]) * edge + shake(rng)),
                                           T((b + s[1]) * edge + shake(rng)),
                                           T((c + s[2]) * edge + shake(rng)));
                }
    std::shuffle(positions.begin(), positions.end(), rng);
    std::vector<T> radii(positions.size(), T(1));
    return {std::move(name), PeriodicCell<T>::cube(T(edge * cells_per_edge)), std::move(positions),
            std::move(radii)};
}

// The configurations every list is checked on. Radii are O(1); cutoffs in the tests are about
// 2 r_max + 0.3, and every cell hosts them (each scene is checked by brute_force_pairs).
// size_factor scales the particle counts (not of the few-bins scenes, whose cell size is the point).
template <class T>
std::vector<Scene<T>> standard_scenes(double size_factor = 1.0) {
    auto n = [&](std::size_t count) {
        return static_cast<std::size_t>(static_cast<double>(count) * size_factor);
    };
    const int fcc_cells = size_factor < 0.75 ? 4 : 5;
    std::vector<Scene<T>> scenes;
    scenes.push_back(random_scene<T>("random dilute D=0.3", 1, n(400), 0.3, 1.0, 1.0, cube_shape()));
    scenes.push_back(
        random_scene<T>("random dense D=0.95 (deep overlaps)", 2, n(600), 0.95, 1.0, 1.0, cube_shape()));
    scenes.push_back(fcc_scene<T>("fcc compressed to D=0.95, h/R=0.16", 3, fcc_cells, 0.95, 0.05));
    scenes.push_back(
        random_scene<T>("polydisperse r in [0.5,1.5] D=0.7", 4, n(600), 0.7, 0.5, 1.5, cube_shape()));
    scenes.push_back(
        random_scene<T>("sheared gamma=0.6 D=0.8", 5, n(500), 0.8, 0.8, 1.2, sheared_shape(0.6)));
    scenes.push_back(random_scene<T>("triclinic D=0.85", 6, n(500), 0.85, 0.9, 1.1, triclinic_shape()));
    scenes.push_back(random_scene<T>("few bins: 2 per direction", 7, 40, 0.6, 1.0, 1.0, cube_shape()));
    scenes.push_back(random_scene<T>("mixed bins: 2 along x, many along y, z", 8, 300, 0.6, 1.0, 1.0,
                                     elongated_shape(2.3)));
    return scenes;
}

}  // namespace powdem_test
