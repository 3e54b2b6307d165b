#pragma once
/// \file
/// The scene to render, as plain geometry in a local frame l (metres; the
/// program uses NED at the landing threshold, computed exactly from geodetic
/// coordinates through the earth model; this library never sees geodetic
/// coordinates).
///
/// Ground surfaces are drawn in layers, each over the previous one whatever
/// the depth (outer fields, airport grass, pavement, markings): painted lines
/// and pavements lie on the ground, so layering is exact where polygon offset
/// would only push the z-fighting further away. Inside a layer, surfaces must
/// not overlap (objects with relief go in the Objects layer, depth tested).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

namespace hybridnav::render {

/// Linear RGB in [0, 1].
struct Color {
  float r = 1.0f;
  float g = 1.0f;
  float b = 1.0f;
};

enum class Layer : int { Fields = 0, Roads = 1, Grass = 2, Pavement = 3, Markings = 4, Objects = 5 };
inline constexpr int kLayerCount = 6;

/// An 8-bit RGB texture, rows from v = 0 (first row) up.
struct Texture {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;  ///< width * height * 3
  bool repeat = true;
};

/// A triangle mesh of one colour (times its texture, if any).
struct Surface {
  std::string name;
  Layer layer = Layer::Pavement;
  Color color;
  std::vector<Eigen::Vector3d> vertices_l;
  std::vector<std::array<int, 3>> triangles;
  std::vector<Eigen::Vector2d> tex_coords;  ///< empty, or one per vertex
  int texture = -1;                         ///< index in Scene::textures, -1: none

  /// Appends a convex polygon (fan triangulation).
  void addPolygon(const std::vector<Eigen::Vector3d>& points_l);
  /// Appends the quad a, b, c, d (in order around it).
  void addQuad(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c, const Eigen::Vector3d& d);
};

struct Scene {
  std::deque<Surface> surfaces;  ///< a deque: references from add() stay valid
  std::vector<Texture> textures;
  Color sky_horizon{0.78f, 0.84f, 0.90f};  ///< background at the bottom of the image
  Color sky_zenith{0.36f, 0.53f, 0.78f};   ///< background at the top of the image
  /// Appends a surface and returns it.
  Surface& add(const std::string& name, Layer layer, Color color);
};

/// One runway with both of its ends. The landing threshold and the opposite
/// threshold are on the centreline, in l. The designators are those of the
/// two landing directions ("14R" from `threshold`, "32L" from `end`).
struct RunwaySpec {
  std::string designator;
  std::string reverse_designator;
  Eigen::Vector3d threshold_l = Eigen::Vector3d::Zero();
  Eigen::Vector3d end_l = Eigen::Vector3d::Zero();
  double width_m = 45.0;
  /// Unit vector along the runway from the threshold towards the end.
  Eigen::Vector3d direction() const { return (end_l - threshold_l).normalized(); }
  double length_m() const { return (end_l - threshold_l).norm(); }
  /// Unit vector to the right of the centreline as seen on approach (l must be
  /// NED-like: z down).
  Eigen::Vector3d right() const;
  /// Throws std::invalid_argument naming the bad field.
  void validate() const;
};

/// A taxiway: a polyline centreline and a width.
struct TaxiwaySpec {
  std::string name;
  std::vector<Eigen::Vector3d> centreline_l;
  double width_m = 23.0;
};

/// An apron or other paved area (convex polygon).
struct ApronSpec {
  std::string name;
  std::vector<Eigen::Vector3d> outline_l;
};

/// A box building standing on the ground (footprint centre, size, heading).
struct BuildingSpec {
  Eigen::Vector3d base_centre_l = Eigen::Vector3d::Zero();
  double length_m = 50.0;
  double width_m = 20.0;
  double height_m = 10.0;
  double heading_rad = 0.0;  ///< of the length axis, from x towards y of l
};

/// A road or street outside the airport (polyline, width), drawn over the fields.
struct RoadSpec {
  std::vector<Eigen::Vector3d> centreline_l;
  double width_m = 8.0;
};

/// Ground cover of the airport grass and the fields around it. Green (the
/// default) is the mown grass and the crops the frames have always had; the
/// others keep those textures' patterns and texel variation with another
/// colour: dry (straw), soil (bare, ploughed), snow, wet (dark, saturated).
enum class GroundCover { Green, Dry, Soil, Snow, Wet };
/// "green", "dry", "soil", "snow", "wet"; std::nullopt otherwise.
std::optional<GroundCover> parseGroundCover(const std::string& text);
const char* groundCoverName(GroundCover cover);

/// What surrounds the runways, beyond their geometry; the defaults draw
/// today's world.
struct WorldSpec {
  GroundCover ground_cover = GroundCover::Green;
  /// Paved shoulders either side of each runway (m; 0: none), a lighter
  /// asphalt than the runway's (Annex 14, 3.2: 7.5 m for code letter E).
  double shoulder_m = 0.0;
  /// Paved blast pad before each landing threshold (m; 0: none), as wide as
  /// the runway, a lighter asphalt with yellow chevrons (Annex 14, 7.1 and
  /// figure 7-1, pre-threshold area markings).
  double blast_pad_m = 0.0;
};

struct AirportSpec {
  std::vector<RunwaySpec> runways;
  std::vector<TaxiwaySpec> taxiways;
  std::vector<ApronSpec> aprons;
  std::vector<BuildingSpec> buildings;
  std::vector<RoadSpec> roads;
  std::vector<ApronSpec> urban_areas;  ///< built-up ground (convex outlines), under the roads
  /// Radius of curvature of the ground (the earth), m: the ground drops by
  /// d^2 / (2 R) at distance d from the origin of l.
  double earth_radius_m = 6.371e6;
  double ground_half_size_m = 40000.0;  ///< extent of the outer fields
  double grass_half_size_m = 4000.0;    ///< extent of the airport grass around the runways' centre
  std::uint32_t seed = 1;               ///< for the procedural textures
  WorldSpec world;
};

/// Runway markings per ICAO Annex 14 vol. I, 5.2 (precision approach runway):
/// threshold stripes by width (Table 5-1: 18 m 4, 23 m 6, 30 m 8, 45 m 12,
/// 60 m 16 stripes, 30 m long from 6 m past the threshold), designation (9 m
/// numerals 12 m past the stripes, the parallel-runway letter nearer the
/// threshold), aiming point (400 m, Table 5-2 for LDA >= 2400 m), touchdown
/// zone (pattern A, pairs every 150 m), centreline (30 m stripes, 20 m gaps,
/// 0.9 m wide) and edge lines (0.9 m). Appended to `scene` as Markings.
void addRunwayMarkings(Scene& scene, const RunwaySpec& runway);

/// Adds synthetic surroundings around the runways of `spec` (which must have
/// at least one): a perimeter road, country roads across the fields, and a
/// town with a street grid and buildings beyond the far end of the first
/// runway. Deterministic for a given spec.seed. (No real map data: what makes
/// detection hard, long straight edges and clutter, not a survey.)
void addSyntheticSurroundings(AirportSpec& spec);

/// The full airport: fields, grass, pavements, markings, buildings.
Scene buildAirportScene(const AirportSpec& spec);

/// A high-contrast target for tests: a white convex polygon over a black
/// ground-free background.
Scene targetScene(const std::vector<Eigen::Vector3d>& polygon_l);

}  // namespace hybridnav::render
