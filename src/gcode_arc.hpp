#pragma once
// Arc geometry for the G-code front end: centre from R, radius agreement, chord tessellation.

#include <cstddef>
#include <vector>

#include <Eigen/Core>

namespace steadyfeed::gcode {

// The two in-plane axes and the normal axis of an arc plane, as indices 0 = X, 1 = Y, 2 = Z.
// Counter-clockwise means from `first` towards `second`, seen from +normal.
struct ArcPlane {
  int first = 0;   // first in-plane axis
  int second = 1;  // second in-plane axis
  int normal = 2;  // axis that moves linearly in a helix
};

// G17: XY.
inline constexpr ArcPlane plane_xy{0, 1, 2};
// G18: ZX (RS274NGC order, so that G3 is counter-clockwise seen from +Y).
inline constexpr ArcPlane plane_zx{2, 0, 1};
// G19: YZ.
inline constexpr ArcPlane plane_yz{1, 2, 0};

// A circular or helical arc.
struct ArcGeometry {
  Eigen::Vector3d start = Eigen::Vector3d::Zero();   // start point [mm]
  Eigen::Vector3d end = Eigen::Vector3d::Zero();     // programmed end point [mm]
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  // centre in (first, second) coordinates [mm]
  ArcPlane plane = plane_xy;                         // plane of the circle
  bool clockwise = false;                            // G2 (true) or G3 (false)
};

// LinuxCNC's absolute radius tolerance for millimetre programs, 2 * 0.01 mm * sqrt(2) [mm].
inline constexpr double radius_tolerance_mm = 2.0 * 0.01 * 1.4142135623730951;
// The same for inch programs, 2 * 0.001 in * sqrt(2), expressed in [mm].
inline constexpr double radius_tolerance_inch_mm = 2.0 * 0.001 * 1.4142135623730951 * 25.4;

// Whether start and end radii agree by LinuxCNC's rule: reject if the difference exceeds
// 100 * tolerance, or exceeds tolerance while also exceeding 0.1 % of the larger radius.
// tolerance [mm], radii [mm].
bool arc_radii_agree(double start_radius, double end_radius, double tolerance);

// Centre of the arc from p to q (in-plane [mm]) with signed radius [mm] (negative: the longer
// arc). A chord longer than the diameter by at most tolerance [mm] becomes a half circle.
// Returns false when no such circle exists (p == q, or chord too long).
bool arc_centre_from_radius(const Eigen::Vector2d& p, const Eigen::Vector2d& q, double radius,
                            bool clockwise, double tolerance, Eigen::Vector2d& centre);

// Signed sweep angle [rad]: positive counter-clockwise, in (0, 2 pi] or [-2 pi, 0); an arc whose
// end equals its start in the plane is a full circle.
double arc_sweep(const ArcGeometry& arc);

// Appends the arc's chord end points after its start to out, the last being exactly arc.end.
// Chords deviate from the arc by at most chord_tolerance [mm] and span at most 90 degrees; no
// point equals the one before it (or the start), so a chord end that rounds onto its
// neighbour, far from the origin, is left out.
// Returns false, appending nothing, if more than max_chords chords would be needed.
bool tessellate_arc(const ArcGeometry& arc, double chord_tolerance, std::size_t max_chords,
                    std::vector<Eigen::Vector3d>& out);

}  // namespace steadyfeed::gcode
