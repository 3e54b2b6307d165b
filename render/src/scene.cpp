#include "hybridnav/render/scene.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <stdexcept>

namespace hybridnav::render {
namespace {

/// Small deterministic hash-based value noise (no global generator state).
std::uint32_t hash32(std::uint32_t x) {
  x ^= x >> 16;
  x *= 0x7feb352dU;
  x ^= x >> 15;
  x *= 0x846ca68bU;
  x ^= x >> 16;
  return x;
}

double unitHash(std::uint32_t seed, int i, int j) {
  const std::uint32_t h = hash32(
      seed ^ hash32(static_cast<std::uint32_t>(i) * 0x9E3779B1U ^ hash32(static_cast<std::uint32_t>(j) + 0x85EBCA77U)));
  return static_cast<double>(h) / 4294967295.0;
}

/// Smooth value noise in [0, 1] at (x, y) in cells, periodic with `period` cells.
double valueNoise(std::uint32_t seed, double x, double y, int period) {
  const int i0 = static_cast<int>(std::floor(x)), j0 = static_cast<int>(std::floor(y));
  const double fx = x - i0, fy = y - j0;
  auto at = [&](int i, int j) {
    return unitHash(seed, ((i % period) + period) % period, ((j % period) + period) % period);
  };
  const double sx = fx * fx * (3.0 - 2.0 * fx), sy = fy * fy * (3.0 - 2.0 * fy);
  const double a = at(i0, j0) + sx * (at(i0 + 1, j0) - at(i0, j0));
  const double b = at(i0, j0 + 1) + sx * (at(i0 + 1, j0 + 1) - at(i0, j0 + 1));
  return a + sy * (b - a);
}

std::uint8_t toByte(double v) {
  return static_cast<std::uint8_t>(std::clamp(v, 0.0, 1.0) * 255.0 + 0.5);
}

/// A texel of the green textures in another ground cover: the cover's own
/// colour times the texel's brightness relative to the green mean (so the
/// patterns, hedges and noise remain), linear RGB.
std::array<double, 3> covered(GroundCover cover, const std::array<double, 3>& green) {
  if (cover == GroundCover::Green) return green;
  static constexpr double kGreenMean = (0.36 + 0.43 + 0.24) / 3.0;
  const double s = (green[0] + green[1] + green[2]) / 3.0 / kGreenMean;
  std::array<double, 3> base{};
  double contrast = 1.0;  // how much of the texel variation the cover keeps
  switch (cover) {
    case GroundCover::Dry: base = {0.56, 0.50, 0.33}; break;
    case GroundCover::Soil: base = {0.40, 0.33, 0.25}; break;
    case GroundCover::Snow: base = {0.86, 0.88, 0.91}, contrast = 0.4; break;
    case GroundCover::Wet: base = {0.17, 0.24, 0.13}; break;
    case GroundCover::Green: break;
  }
  const double k = 1.0 + contrast * (s - 1.0);
  return {base[0] * k, base[1] * k, base[2] * k};
}

/// A size x size RGB texture whose texel (x, y) is texel(x, y), linear RGB in [0, 1].
template <class TexelFn>
Texture makeTexture(int size, TexelFn texel) {
  Texture t;
  t.width = t.height = size;
  t.rgb.resize(static_cast<std::size_t>(size) * static_cast<std::size_t>(size) * 3);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const std::array<double, 3> c = texel(x, y);
      const std::size_t o =
          (static_cast<std::size_t>(y) * static_cast<std::size_t>(size) + static_cast<std::size_t>(x)) * 3;
      for (int k = 0; k < 3; ++k) t.rgb[o + static_cast<std::size_t>(k)] = toByte(c[static_cast<std::size_t>(k)]);
    }
  return t;
}

/// Fields: jittered-grid Voronoi patches in a palette of crops, meadows and
/// bare soil, with texel noise. Periodic, so it repeats seamlessly.
Texture fieldsTexture(std::uint32_t seed, int size, int cells, GroundCover cover) {
  static const Color palette[] = {{0.36f, 0.45f, 0.22f}, {0.42f, 0.50f, 0.26f}, {0.30f, 0.40f, 0.20f},
                                  {0.55f, 0.52f, 0.33f}, {0.62f, 0.57f, 0.38f}, {0.47f, 0.40f, 0.29f},
                                  {0.38f, 0.44f, 0.25f}, {0.50f, 0.55f, 0.30f}, {0.33f, 0.36f, 0.22f}};
  constexpr int kPalette = static_cast<int>(sizeof palette / sizeof palette[0]);
  const double cell = static_cast<double>(size) / cells;
  auto wrap = [cells](int i) { return ((i % cells) + cells) % cells; };
  return makeTexture(size, [&](int x, int y) {
    const double gx = x / cell, gy = y / cell;
    const int ci = static_cast<int>(std::floor(gx)), cj = static_cast<int>(std::floor(gy));
    double best = 1e30, second = 1e30;
    int best_i = 0, best_j = 0;
    for (int dj = -1; dj <= 1; ++dj)
      for (int di = -1; di <= 1; ++di) {
        const int i = ci + di, j = cj + dj;
        const double px = i + 0.15 + 0.7 * unitHash(seed, wrap(i), wrap(j));
        const double py = j + 0.15 + 0.7 * unitHash(seed + 17U, wrap(i), wrap(j));
        const double d2 = (gx - px) * (gx - px) + (gy - py) * (gy - py);
        if (d2 < best) {
          second = best;
          best = d2;
          best_i = wrap(i);
          best_j = wrap(j);
        } else if (d2 < second) {
          second = d2;
        }
      }
    const int k = static_cast<int>(unitHash(seed + 5U, best_i, best_j) * kPalette) % kPalette;
    const Color c = palette[k];
    // Hedge/track between fields: darker where the two nearest sites are equidistant.
    const double edge = (std::sqrt(second) - std::sqrt(best)) * cell;
    const double hedge = edge < 1.2 ? 0.72 : 1.0;
    // Furrows along each field's own direction, and texel noise.
    const double angle = unitHash(seed + 9U, best_i, best_j) * M_PI;
    const double furrow = 1.0 + 0.05 * std::sin((x * std::cos(angle) + y * std::sin(angle)) * 1.3);
    const double noise = 0.92 + 0.16 * valueNoise(seed + 3U, x / 3.0, y / 3.0, size / 3 > 0 ? size / 3 : 1);
    const double s = hedge * furrow * noise;
    return covered(cover, {static_cast<double>(c.r) * s, static_cast<double>(c.g) * s, static_cast<double>(c.b) * s});
  });
}

/// Mown airport grass: low-frequency patches and mowing strips, fine noise.
Texture grassTexture(std::uint32_t seed, int size, GroundCover cover) {
  return makeTexture(size, [&](int x, int y) {
    const double low = valueNoise(seed, x / 64.0, y / 64.0, size / 64);
    const double mid = valueNoise(seed + 1U, x / 8.0, y / 8.0, size / 8);
    const double fine = unitHash(seed + 2U, x, y);
    const double strip = ((x / (size / 8)) % 2 == 0) ? 1.04 : 0.96;
    const double s = (0.78 + 0.30 * low) * (0.92 + 0.12 * mid) * (0.94 + 0.12 * fine) * strip;
    // Dry patches shift the hue towards straw.
    const double dry = std::clamp(2.5 * (valueNoise(seed + 4U, x / 128.0, y / 128.0, size / 128) - 0.55), 0.0, 1.0);
    return covered(cover, {(0.36 + 0.14 * dry) * s, (0.43 + 0.04 * dry) * s, (0.24 + 0.04 * dry) * s});
  });
}

/// Asphalt: grey with fine noise and darker rubber deposits handled by colour.
Texture asphaltTexture(std::uint32_t seed, int size) {
  return makeTexture(size, [&](int x, int y) {
    const double mid = valueNoise(seed, x / 16.0, y / 16.0, size / 16);
    const double fine = unitHash(seed + 1U, x, y);
    const double s = (0.93 + 0.10 * mid) * (0.95 + 0.10 * fine);
    return std::array<double, 3>{s, s, s * 1.02};
  });
}

/// 3 x 5 block glyphs (rows from the top), enough for runway designators.
const std::map<char, std::array<const char*, 5>>& glyphs() {
  static const std::map<char, std::array<const char*, 5>> table = {
      {'0', {"###", "#.#", "#.#", "#.#", "###"}}, {'1', {".#.", "##.", ".#.", ".#.", "###"}},
      {'2', {"###", "..#", "###", "#..", "###"}}, {'3', {"###", "..#", ".##", "..#", "###"}},
      {'4', {"#.#", "#.#", "###", "..#", "..#"}}, {'5', {"###", "#..", "###", "..#", "###"}},
      {'6', {"###", "#..", "###", "#.#", "###"}}, {'7', {"###", "..#", "..#", "..#", "..#"}},
      {'8', {"###", "#.#", "###", "#.#", "###"}}, {'9', {"###", "#.#", "###", "..#", "###"}},
      {'L', {"#..", "#..", "#..", "#..", "###"}}, {'R', {"##.", "#.#", "##.", "#.#", "#.#"}},
      {'C', {"###", "#..", "#..", "#..", "###"}}};
  return table;
}

/// A rectangle on the runway plane: along-track [s0, s1] from the threshold,
/// cross-track [l0, l1] (right positive), lifted onto the runway surface.
struct RunwayFrame {
  Eigen::Vector3d origin, along, right;
  double length;
  Eigen::Vector3d end_drop;  ///< height change per metre along (already in `along`)
  Eigen::Vector3d at(double s, double l) const { return origin + s * along + l * right; }
};

void addRect(Surface& surface, const RunwayFrame& f, double s0, double s1, double l0, double l1) {
  surface.addQuad(f.at(s0, l0), f.at(s1, l0), f.at(s1, l1), f.at(s0, l1));
}

void addText(Surface& surface, const RunwayFrame& f, const std::string& text, double s0, double height, double width,
             double gap) {
  const double total = static_cast<double>(text.size()) * width + static_cast<double>(text.size() - 1) * gap;
  double l = -0.5 * total;
  const double cell_w = width / 3.0, cell_h = height / 5.0;
  for (char ch : text) {
    const auto it = glyphs().find(ch);
    if (it != glyphs().end()) {
      for (int row = 0; row < 5; ++row) {
        const char* bits = it->second[static_cast<std::size_t>(row)];
        // Top row of the glyph is the farthest from the threshold.
        const double s_top = s0 + height - row * cell_h;
        int col = 0;
        while (col < 3) {
          if (bits[col] != '#') {
            ++col;
            continue;
          }
          int end = col;
          while (end < 3 && bits[end] == '#') ++end;
          addRect(surface, f, s_top - cell_h, s_top, l + col * cell_w, l + end * cell_w);
          col = end;
        }
      }
    }
    l += width + gap;
  }
}

int thresholdStripeCount(double width_m) {
  if (width_m < 20.5) return 4;
  if (width_m < 26.5) return 6;
  if (width_m < 37.5) return 8;
  if (width_m < 52.5) return 12;
  return 16;
}

/// Markings of one landing direction (its threshold at s = 0).
void addEndMarkings(Surface& white, const RunwayFrame& f, double width_m, const std::string& designator) {
  const double half = 0.5 * width_m;
  // Threshold stripes: 1.8 m wide, laterally to within 3 m of the edges,
  // the two centre stripes separated by a double space (Annex 14, 5.2.4).
  const int n = thresholdStripeCount(width_m);
  const double span = half - 3.0;  // outer edge of the outermost stripe
  const int per_side = n / 2;
  // Per side: half the centre space, then stripe, space, stripe...: span = k (stripe + space).
  const double stripe = std::min(1.8, 0.5 * span / per_side);
  const double space = span / per_side - stripe;
  for (int side = -1; side <= 1; side += 2)
    for (int k = 0; k < per_side; ++k) {
      const double inner = space + k * (stripe + space);
      addRect(white, f, 6.0, 36.0, side * inner, side * (inner + stripe));
    }
  // Designation: number (and letter) 9 m tall, 12 m past the stripes; the
  // letter of a parallel runway nearer the threshold.
  std::string number = designator, letter;
  if (!designator.empty() && std::isalpha(static_cast<unsigned char>(designator.back()))) {
    number = designator.substr(0, designator.size() - 1);
    letter = designator.substr(designator.size() - 1);
  }
  double s = 48.0;
  if (!letter.empty()) {
    addText(white, f, letter, s, 9.0, 4.0, 1.5);
    s += 9.0 + 3.0;
  }
  addText(white, f, number, s, 9.0, 4.0, 1.5);
  // Touchdown zone, pattern A (pairs every 150 m, 22.5 m x 3 m stripes spaced
  // 1.5 m, inner edges aligned with the aiming point) and the aiming point at
  // 400 m (60 m x 8 m, inner edges 20 m apart).
  const double inner = 10.0;
  struct Pair {
    double s;
    int stripes;
  };
  for (const Pair& p : {Pair{150.0, 3}, Pair{300.0, 3}, Pair{600.0, 2}, Pair{750.0, 2}, Pair{900.0, 1}}) {
    if (p.s + 22.5 > 0.5 * f.length) break;
    for (int side = -1; side <= 1; side += 2)
      for (int k = 0; k < p.stripes; ++k) {
        const double l0 = inner + k * (3.0 + 1.5);
        addRect(white, f, p.s, p.s + 22.5, side * l0, side * (l0 + 3.0));
      }
  }
  if (460.0 < 0.5 * f.length)
    for (int side = -1; side <= 1; side += 2) addRect(white, f, 400.0, 460.0, side * inner, side * (inner + 8.0));
}

Surface& ensure(Scene& scene, const std::string& name, Layer layer, Color color) {
  for (auto& s : scene.surfaces)
    if (s.name == name) return s;
  return scene.add(name, layer, color);
}

}  // namespace

std::optional<GroundCover> parseGroundCover(const std::string& text) {
  for (GroundCover c : {GroundCover::Green, GroundCover::Dry, GroundCover::Soil, GroundCover::Snow, GroundCover::Wet})
    if (text == groundCoverName(c)) return c;
  return std::nullopt;
}

const char* groundCoverName(GroundCover cover) {
  switch (cover) {
    case GroundCover::Green: return "green";
    case GroundCover::Dry: return "dry";
    case GroundCover::Soil: return "soil";
    case GroundCover::Snow: return "snow";
    case GroundCover::Wet: return "wet";
  }
  return "green";
}

void Surface::addPolygon(const std::vector<Eigen::Vector3d>& points_l) {
  if (points_l.size() < 3) return;
  const int base = static_cast<int>(vertices_l.size());
  vertices_l.insert(vertices_l.end(), points_l.begin(), points_l.end());
  for (int i = 1; i + 1 < static_cast<int>(points_l.size()); ++i) triangles.push_back({base, base + i, base + i + 1});
}

void Surface::addQuad(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                      const Eigen::Vector3d& d) {
  addPolygon({a, b, c, d});
}

Surface& Scene::add(const std::string& name, Layer layer, Color color) {
  Surface s;
  s.name = name;
  s.layer = layer;
  s.color = color;
  surfaces.push_back(std::move(s));
  return surfaces.back();
}

Eigen::Vector3d RunwaySpec::right() const {
  const Eigen::Vector3d down(0.0, 0.0, 1.0);
  return down.cross(direction()).normalized();
}

void RunwaySpec::validate() const {
  auto fail = [this](const std::string& field, double value, const std::string& accepted) {
    throw std::invalid_argument("runway " + designator + ": " + field + " = " + std::to_string(value) +
                                " is invalid (accepted: " + accepted + ")");
  };
  if (!(width_m >= 3.0 && width_m <= 150.0)) fail("width_m", width_m, "[3, 150] m");
  const double length = length_m();
  if (!(length >= 100.0 && length <= 8000.0))
    fail("length (threshold to end)", length, "[100, 8000] m; thresholds must not coincide");
  const Eigen::Vector3d d = end_l - threshold_l;
  if (!(std::abs(d.z()) < 0.05 * d.head<2>().norm())) fail("slope", d.z() / length, "below 5 %");
}

void addRunwayMarkings(Scene& scene, const RunwaySpec& runway) {
  runway.validate();
  Surface& white = ensure(scene, "runway markings", Layer::Markings, {0.92f, 0.92f, 0.90f});
  const double length = runway.length_m();
  const RunwayFrame forward{runway.threshold_l, runway.direction(), runway.right(), length, Eigen::Vector3d::Zero()};
  const RunwayFrame backward{runway.end_l, -runway.direction(), -runway.right(), length, Eigen::Vector3d::Zero()};
  addEndMarkings(white, forward, runway.width_m, runway.designator);
  if (!runway.reverse_designator.empty()) addEndMarkings(white, backward, runway.width_m, runway.reverse_designator);
  // Edge lines, the whole length; centreline between the designations.
  const double half = 0.5 * runway.width_m;
  addRect(white, forward, 0.0, length, -half, -half + 0.9);
  addRect(white, forward, 0.0, length, half - 0.9, half);
  const double start = 75.0, stop = length - 75.0;
  for (double s = start; s + 30.0 <= stop; s += 50.0) addRect(white, forward, s, s + 30.0, -0.45, 0.45);
}

Scene buildAirportScene(const AirportSpec& spec) {
  Scene scene;
  if (spec.runways.empty()) throw std::invalid_argument("airport scene: no runway");
  for (const auto& r : spec.runways) r.validate();
  // Ground height: mean runway height, dropping with the earth's curvature.
  double z0 = 0.0;
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  for (const auto& r : spec.runways) {
    z0 += 0.5 * (r.threshold_l.z() + r.end_l.z());
    centre += 0.5 * (r.threshold_l.head<2>() + r.end_l.head<2>());
  }
  z0 /= static_cast<double>(spec.runways.size());
  centre /= static_cast<double>(spec.runways.size());
  const double radius = spec.earth_radius_m;
  auto ground = [&](double x, double y) { return Eigen::Vector3d(x, y, z0 + (x * x + y * y) / (2.0 * radius)); };

  // The airport grass rectangle, in the first runway's axes: the runways and
  // aprons with margins.
  const Eigen::Vector3d along = spec.runways.front().direction(), right = spec.runways.front().right();
  double s_min = 1e30, s_max = -1e30, l_min = 1e30, l_max = -1e30;
  for (const auto& r : spec.runways)
    for (const Eigen::Vector3d& p : {r.threshold_l, r.end_l}) {
      const Eigen::Vector2d q(p.head<2>().dot(along.head<2>()), p.head<2>().dot(right.head<2>()));
      s_min = std::min(s_min, q.x()), s_max = std::max(s_max, q.x());
      l_min = std::min(l_min, q.y()), l_max = std::max(l_max, q.y());
    }
  for (const auto& a : spec.aprons)
    for (const auto& p : a.outline_l) {
      const double l = p.head<2>().dot(right.head<2>());
      l_min = std::min(l_min, l), l_max = std::max(l_max, l);
    }
  s_min -= 1200.0, s_max += 600.0, l_min -= 400.0, l_max += 400.0;
  auto underGrass = [&](const Eigen::Vector3d& p) {
    const double s = p.head<2>().dot(along.head<2>()), l = p.head<2>().dot(right.head<2>());
    return s > s_min && s < s_max && l > l_min && l < l_max;
  };

  // Outer fields: a grid denser near the airport, texture repeating every 6 km,
  // with a hole under the airport grass (less overdraw for llvmpipe).
  scene.textures.push_back(fieldsTexture(spec.seed, 1024, 24, spec.world.ground_cover));
  Surface& fields = scene.add("fields", Layer::Fields, {1.0f, 1.0f, 1.0f});
  fields.texture = 0;
  constexpr int kGrid = 48;
  constexpr double kFieldsPeriod_m = 6000.0;
  std::vector<double> coords;
  for (int i = 0; i <= kGrid; ++i) {
    const double t = -1.0 + 2.0 * i / kGrid;
    coords.push_back(spec.ground_half_size_m * t * std::abs(t));
  }
  for (double y : coords)
    for (double x : coords) {
      fields.vertices_l.push_back(ground(centre.x() + x, centre.y() + y));
      fields.tex_coords.emplace_back((centre.x() + x) / kFieldsPeriod_m, (centre.y() + y) / kFieldsPeriod_m);
    }
  for (int j = 0; j < kGrid; ++j)
    for (int i = 0; i < kGrid; ++i) {
      const int a = j * (kGrid + 1) + i, b = a + 1, c = a + kGrid + 2, d = a + kGrid + 1;
      const auto& v = fields.vertices_l;
      if (underGrass(v[static_cast<std::size_t>(a)]) && underGrass(v[static_cast<std::size_t>(b)]) &&
          underGrass(v[static_cast<std::size_t>(c)]) && underGrass(v[static_cast<std::size_t>(d)]))
        continue;
      fields.triangles.push_back({a, b, c});
      fields.triangles.push_back({a, c, d});
    }

  // Airport grass: the rectangle around all runways (in the first runway's
  // axes) with a 250 m margin, 64 m texture tiles.
  scene.textures.push_back(grassTexture(spec.seed + 100U, 512, spec.world.ground_cover));
  Surface& grass = scene.add("airport grass", Layer::Grass, {1.0f, 1.0f, 1.0f});
  grass.texture = 1;
  {
    constexpr int kCells = 16;
    constexpr double kTile_m = 64.0;
    for (int j = 0; j <= kCells; ++j)
      for (int i = 0; i <= kCells; ++i) {
        const double s = s_min + (s_max - s_min) * i / kCells, l = l_min + (l_max - l_min) * j / kCells;
        const Eigen::Vector2d xy = s * along.head<2>() + l * right.head<2>();
        grass.vertices_l.push_back(ground(xy.x(), xy.y()));
        grass.tex_coords.emplace_back(s / kTile_m, l / kTile_m);
      }
    for (int j = 0; j < kCells; ++j)
      for (int i = 0; i < kCells; ++i) {
        const int a = j * (kCells + 1) + i, b = a + 1, c = a + kCells + 2, d = a + kCells + 1;
        grass.triangles.push_back({a, b, c});
        grass.triangles.push_back({a, c, d});
      }
  }

  // Pavement: runways (asphalt texture, 16 m tiles), taxiways and aprons (lighter concrete).
  scene.textures.push_back(asphaltTexture(spec.seed + 200U, 256));
  Surface& asphalt = scene.add("runways", Layer::Pavement, {0.34f, 0.34f, 0.35f});
  asphalt.texture = 2;
  Surface& concrete = scene.add("taxiways and aprons", Layer::Pavement, {0.50f, 0.50f, 0.49f});
  concrete.texture = 2;
  constexpr double kAsphaltTile_m = 16.0;
  for (const auto& r : spec.runways) {
    const Eigen::Vector3d half_width = r.right() * (0.5 * r.width_m);
    const std::vector<Eigen::Vector3d> quad = {r.threshold_l - half_width, r.end_l - half_width, r.end_l + half_width,
                                               r.threshold_l + half_width};
    asphalt.addPolygon(quad);
    const double length = r.length_m();
    asphalt.tex_coords.emplace_back(0.0, 0.0);
    asphalt.tex_coords.emplace_back(length / kAsphaltTile_m, 0.0);
    asphalt.tex_coords.emplace_back(length / kAsphaltTile_m, r.width_m / kAsphaltTile_m);
    asphalt.tex_coords.emplace_back(0.0, r.width_m / kAsphaltTile_m);
    addRunwayMarkings(scene, r);
  }
  Surface& yellow = ensure(scene, "taxiway markings", Layer::Markings, {0.85f, 0.70f, 0.15f});
  if (spec.world.shoulder_m > 0.0 || spec.world.blast_pad_m > 0.0) {
    Surface& light = scene.add("shoulders and blast pads", Layer::Pavement, {0.42f, 0.41f, 0.40f});
    light.texture = 2;
    auto lightQuad = [&](const std::vector<Eigen::Vector3d>& pts) {
      light.addPolygon(pts);
      for (const auto& p : pts) light.tex_coords.emplace_back(p.x() / kAsphaltTile_m, p.y() / kAsphaltTile_m);
    };
    for (const auto& r : spec.runways) {
      const Eigen::Vector3d d = r.direction(), side = r.right();
      const double half = 0.5 * r.width_m, pad = spec.world.blast_pad_m, sh = spec.world.shoulder_m;
      auto at = [&](double s_m, double l_m) { return Eigen::Vector3d(r.threshold_l + s_m * d + l_m * side); };
      const double length = r.length_m();
      if (sh > 0.0)
        for (int k = -1; k <= 1; k += 2) {
          const double l0 = k * half, l1 = k * (half + sh);
          lightQuad({at(-pad, l0), at(length + pad, l0), at(length + pad, l1), at(-pad, l1)});
        }
      if (pad > 0.0) {
        lightQuad({at(-pad, -half), at(0.0, -half), at(0.0, half), at(-pad, half)});
        lightQuad({at(length, -half), at(length + pad, -half), at(length + pad, half), at(length, half)});
        // Chevrons pointing to the threshold, 0.9 m wide, every 30 m (figure 7-1).
        for (double s0 = -pad + 15.0; s0 < -10.0; s0 += 30.0)
          for (int k = -1; k <= 1; k += 2) {
            const Eigen::Vector3d a = at(s0, 0.0), b = at(s0 - 0.5 * half, k * (half - 1.5));
            const Eigen::Vector3d w = d * 0.9;
            yellow.addQuad(a, b, b + w, a + w);
          }
      }
    }
  }
  auto concreteQuad = [&](const std::vector<Eigen::Vector3d>& pts) {
    concrete.addPolygon(pts);
    for (const auto& p : pts) concrete.tex_coords.emplace_back(p.x() / kAsphaltTile_m, p.y() / kAsphaltTile_m);
  };
  for (const auto& t : spec.taxiways) {
    for (std::size_t i = 0; i + 1 < t.centreline_l.size(); ++i) {
      const Eigen::Vector3d a = t.centreline_l[i], b = t.centreline_l[i + 1];
      const Eigen::Vector3d d = (b - a).normalized();
      const Eigen::Vector3d side = Eigen::Vector3d(0.0, 0.0, 1.0).cross(d).normalized();
      // Extend each segment by half a width so that joints are filled.
      const Eigen::Vector3d a2 = a - d * (0.5 * t.width_m), b2 = b + d * (0.5 * t.width_m);
      const Eigen::Vector3d w = side * (0.5 * t.width_m);
      concreteQuad({a2 - w, b2 - w, b2 + w, a2 + w});
      const Eigen::Vector3d c = side * 0.15;
      yellow.addQuad(a - c, b - c, b + c, a + c);
    }
  }
  for (const auto& a : spec.aprons) concreteQuad(a.outline_l);

  // Built-up ground and roads (over the fields, under the airport grass).
  if (!spec.urban_areas.empty() || !spec.roads.empty()) {
    Surface& urban = scene.add("built-up ground", Layer::Roads, {0.46f, 0.45f, 0.42f});
    urban.texture = 2;
    for (const auto& a : spec.urban_areas) {
      urban.addPolygon(a.outline_l);
      for (const auto& p : a.outline_l) urban.tex_coords.emplace_back(p.x() / 40.0, p.y() / 40.0);
    }
    Surface& road = scene.add("roads", Layer::Roads, {0.30f, 0.30f, 0.31f});
    for (const auto& r : spec.roads)
      for (std::size_t i = 0; i + 1 < r.centreline_l.size(); ++i) {
        const Eigen::Vector3d a = r.centreline_l[i], b = r.centreline_l[i + 1];
        const Eigen::Vector3d side = Eigen::Vector3d(0.0, 0.0, 1.0).cross((b - a).normalized()) * (0.5 * r.width_m);
        road.addQuad(a - side, b - side, b + side, a + side);
      }
  }

  // Buildings: boxes lit by a sun from the south-west (faces shaded by hand,
  // the scene is drawn without lighting).
  if (!spec.buildings.empty()) {
    Surface& roofs = scene.add("roofs", Layer::Objects, {0.62f, 0.62f, 0.64f});
    Surface& lit = scene.add("walls lit", Layer::Objects, {0.78f, 0.76f, 0.72f});
    Surface& shade = scene.add("walls shaded", Layer::Objects, {0.45f, 0.45f, 0.47f});
    const Eigen::Vector2d sun(-0.7, -0.7);  // towards the sun, north-east horizontal
    for (const auto& b : spec.buildings) {
      const Eigen::Vector3d u(std::cos(b.heading_rad), std::sin(b.heading_rad), 0.0);
      const Eigen::Vector3d v(-u.y(), u.x(), 0.0);
      const Eigen::Vector3d up(0.0, 0.0, -b.height_m);
      std::array<Eigen::Vector3d, 4> base;
      const double hl = 0.5 * b.length_m, hw = 0.5 * b.width_m;
      base[0] = b.base_centre_l - hl * u - hw * v;
      base[1] = b.base_centre_l + hl * u - hw * v;
      base[2] = b.base_centre_l + hl * u + hw * v;
      base[3] = b.base_centre_l - hl * u + hw * v;
      roofs.addQuad(base[0] + up, base[1] + up, base[2] + up, base[3] + up);
      for (int k = 0; k < 4; ++k) {
        const Eigen::Vector3d& p = base[static_cast<std::size_t>(k)];
        const Eigen::Vector3d& q = base[static_cast<std::size_t>((k + 1) % 4)];
        const Eigen::Vector3d outward = Eigen::Vector3d(0.0, 0.0, 1.0).cross(q - p).normalized();
        Surface& face = outward.head<2>().dot(sun) > 0.0 ? lit : shade;
        face.addQuad(p, q, q + up, p + up);
      }
    }
  }
  return scene;
}

void addSyntheticSurroundings(AirportSpec& spec) {
  if (spec.runways.empty()) throw std::invalid_argument("synthetic surroundings: no runway");
  const RunwaySpec& main = spec.runways.front();
  const Eigen::Vector3d along = main.direction(), right = main.right();
  const double length = main.length_m();
  const double z = 0.5 * (main.threshold_l.z() + main.end_l.z());
  const double radius = spec.earth_radius_m;
  auto at = [&](double s, double l) {
    Eigen::Vector3d p = main.threshold_l + s * along + l * right;
    p.z() = z + (p.x() * p.x() + p.y() * p.y()) / (2.0 * radius);
    return p;
  };
  auto road = [&](std::vector<Eigen::Vector3d> points, double width) {
    // Densify so that long roads follow the earth's curvature.
    RoadSpec r;
    r.width_m = width;
    for (std::size_t i = 0; i + 1 < points.size(); ++i) {
      const int steps = std::max(1, static_cast<int>((points[i + 1] - points[i]).norm() / 500.0));
      for (int k = 0; k < steps; ++k) {
        Eigen::Vector3d p = points[i] + (points[i + 1] - points[i]) * (static_cast<double>(k) / steps);
        p.z() = z + (p.x() * p.x() + p.y() * p.y()) / (2.0 * radius);
        r.centreline_l.push_back(p);
      }
    }
    r.centreline_l.push_back(points.back());
    spec.roads.push_back(r);
  };
  std::uint32_t state = hash32(spec.seed * 2654435761U + 7U);
  auto random = [&state]() {
    state = hash32(state + 0x9E3779B9U);
    return static_cast<double>(state) / 4294967295.0;
  };
  // Perimeter road around the airport grass, country roads across the fields.
  const double s0 = -1300.0, s1 = length + 700.0, l0 = -900.0, l1 = 500.0;
  road({at(s0, l0), at(s1, l0), at(s1, l1), at(s0, l1), at(s0, l0)}, 7.0);
  for (int k = 0; k < 10; ++k) {
    const double angle = random() * M_PI;
    const double offset = (random() - 0.5) * 24000.0;
    const Eigen::Vector3d d(std::cos(angle), std::sin(angle), 0.0), n(-d.y(), d.x(), 0.0);
    const Eigen::Vector3d c = main.threshold_l + offset * n;
    // Stop at the perimeter road: the airport is fenced.
    Eigen::Vector3d a = c - 20000.0 * d, b = c + 20000.0 * d;
    road({a, b}, 6.0 + 4.0 * random());
  }
  // A town beyond the far end: street grid, built-up ground, buildings.
  const double t0 = length + 2500.0, t1 = length + 7500.0, w = 3000.0;
  spec.urban_areas.push_back({"town", {at(t0, -w), at(t1, -w), at(t1, w), at(t0, w)}});
  for (double s = t0; s <= t1 + 1.0; s += 250.0) road({at(s, -w), at(s, w)}, 10.0);
  for (double l = -w; l <= w + 1.0; l += 250.0) road({at(t0, l), at(t1, l)}, 10.0);
  road({at(s1, 0.0), at(t0, 0.0)}, 14.0);  // the road into town
  const double heading = std::atan2(along.y(), along.x());
  for (double s = t0 + 20.0; s < t1 - 100.0; s += 250.0)
    for (double l = -w + 20.0; l < w - 100.0; l += 250.0)
      for (int k = 0; k < 4; ++k) {
        if (random() < 0.25) continue;
        BuildingSpec b;
        b.length_m = 40.0 + 50.0 * random();
        b.width_m = 25.0 + 40.0 * random();
        b.height_m = 6.0 + 24.0 * random() * random();
        b.base_centre_l = at(s + 60.0 + (k % 2) * 110.0, l + 60.0 + (k / 2) * 110.0);
        b.heading_rad = heading;
        spec.buildings.push_back(b);
      }
}

Scene targetScene(const std::vector<Eigen::Vector3d>& polygon_l) {
  Scene scene;
  scene.sky_horizon = scene.sky_zenith = {0.0f, 0.0f, 0.0f};
  Surface& s = scene.add("target", Layer::Pavement, {1.0f, 1.0f, 1.0f});
  s.addPolygon(polygon_l);
  return scene;
}

}  // namespace hybridnav::render
