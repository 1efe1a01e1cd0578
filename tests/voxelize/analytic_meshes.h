// Analytic test meshes for the voxelize tests (triangle soups built here, not read from files), and helpers
// that read a voxelization back as plain sets.
#pragma once

#include <array>
#include <cstdint>
#include <random>
#include <set>
#include <tuple>
#include <vector>

#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>

#include "tools/mesh_import/mesh_import.h"
#include "tools/voxelize/voxelize.h"

namespace vxp::test {

// Icosphere: an icosahedron subdivided `subdivisions` times (20 * 4^s triangles), vertices on the sphere.
TriangleSoup icosphere(const glm::dvec3& centre, double radius, int subdivisions);
// Torus around the z axis.
TriangleSoup torus(double major, double minor, int major_segments, int minor_segments);
// Axis-aligned box [lo, hi] (12 triangles, outward winding), then rotated by `rotation` about the origin.
TriangleSoup box(const glm::dvec3& lo, const glm::dvec3& hi, const glm::dmat3& rotation = glm::dmat3(1.0));
// Rotation by Euler angles (radians) about x, then y, then z.
glm::dmat3 rotation_xyz(double ax, double ay, double az);

// Applies p -> scale * p + offset to every corner.
TriangleSoup transformed(TriangleSoup soup, double scale, const glm::dvec3& offset);

using VoxelSet = std::set<std::tuple<int, int, int>>;
VoxelSet voxel_set(const VoxelGridSet& grids);

// `count` points uniformly distributed over the soup's surface (area-weighted triangle choice).
std::vector<glm::dvec3> sample_surface(const TriangleSoup& soup, std::size_t count, std::uint64_t seed);

// Object point -> voxel (floor of the voxel coordinate).
std::array<int, 3> voxel_of(const GridTransform& grid, const glm::dvec3& p);

}  // namespace vxp::test
