#include "hybridnav/render/renderer.hpp"

#include <vtkActor.h>
#include <vtkCallbackCommand.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkFloatArray.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkImageData.h>
#include <vtkMatrix4x4.h>
#include <vtkNew.h>
#include <vtkOpenGLState.h>
#include <vtkShaderProperty.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRect.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkTexture.h>
#include <vtkUnsignedCharArray.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "headless_window.hpp"
#include "hybridnav/render/conditions.hpp"

namespace hybridnav::render {
namespace {

vtkSmartPointer<vtkActor> makeActor(const Surface& surface, const std::vector<vtkSmartPointer<vtkTexture>>& textures) {
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(static_cast<vtkIdType>(surface.vertices_l.size()));
  for (std::size_t i = 0; i < surface.vertices_l.size(); ++i)
    points->SetPoint(static_cast<vtkIdType>(i), surface.vertices_l[i].data());
  vtkNew<vtkCellArray> polys;
  for (const auto& t : surface.triangles) {
    const vtkIdType ids[3] = {t[0], t[1], t[2]};
    polys->InsertNextCell(3, ids);
  }
  vtkNew<vtkPolyData> poly;
  poly->SetPoints(points);
  poly->SetPolys(polys);
  if (!surface.tex_coords.empty()) {
    vtkNew<vtkFloatArray> tcoords;
    tcoords->SetNumberOfComponents(2);
    tcoords->SetNumberOfTuples(static_cast<vtkIdType>(surface.tex_coords.size()));
    for (std::size_t i = 0; i < surface.tex_coords.size(); ++i)
      tcoords->SetTuple2(static_cast<vtkIdType>(i), surface.tex_coords[i].x(), surface.tex_coords[i].y());
    poly->GetPointData()->SetTCoords(tcoords);
  }
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(poly);
  mapper->StaticOn();
  mapper->ScalarVisibilityOff();
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  vtkProperty* property = actor->GetProperty();
  property->LightingOff();
  property->SetColor(surface.color.r, surface.color.g, surface.color.b);
  property->BackfaceCullingOff();
  if (surface.texture >= 0 && static_cast<std::size_t>(surface.texture) < textures.size() &&
      !surface.tex_coords.empty())
    actor->SetTexture(textures[static_cast<std::size_t>(surface.texture)]);
  return actor;
}

vtkSmartPointer<vtkTexture> makeTexture(const Texture& texture) {
  vtkNew<vtkImageData> image;
  image->SetDimensions(texture.width, texture.height, 1);
  image->AllocateScalars(VTK_UNSIGNED_CHAR, 3);
  std::memcpy(image->GetScalarPointer(), texture.rgb.data(), texture.rgb.size());
  auto t = vtkSmartPointer<vtkTexture>::New();
  t->SetInputData(image);
  t->SetColorModeToDirectScalars();
  t->InterpolateOn();
  t->MipmapOn();
  t->SetRepeat(texture.repeat);
  // The default anisotropic filtering makes llvmpipe tens of times slower.
  t->SetMaximumAnisotropicFiltering(1.0f);
  return t;
}

/// Turns GL blending off while `renderer` draws and on again after it, through
/// VTK's state cache (vtkOpenGLState). VTK keeps blending on (source alpha,
/// one minus source alpha) for every draw, but the scene's surfaces and the
/// gradient background are opaque (alpha 1: a Color has no alpha, textures
/// are RGB), and blending with a source alpha of 1 yields the source colour
/// (OpenGL 4.5 core profile, section 17.3.6, Blending), exactly in llvmpipe's
/// 8-bit arithmetic too (byte-identical frames): without it the frame is the
/// same, and llvmpipe no longer reads and blends the destination's samples
/// for every fragment.
void drawWithoutBlending(vtkRenderer& renderer, detail::HeadlessRenderWindow& window) {
  vtkNew<vtkCallbackCommand> command;
  command->SetClientData(&window);
  command->SetCallback([](vtkObject*, unsigned long event, void* client, void*) {
    vtkOpenGLState* state = static_cast<detail::HeadlessRenderWindow*>(client)->GetState();
    if (event == vtkCommand::StartEvent)
      state->vtkglDisable(GL_BLEND);
    else
      state->vtkglEnable(GL_BLEND);
  });
  renderer.AddObserver(vtkCommand::StartEvent, command);
  renderer.AddObserver(vtkCommand::EndEvent, command);
}

/// Pixel remap of radial distortion: output pixel -> position in the wider
/// ideal (pinhole) rendering, bilinear.
struct DistortionMap {
  geometry::CameraIntrinsics ideal;
  std::vector<float> x, y;  ///< per output pixel, in ideal pixel coordinates
};

DistortionMap makeDistortionMap(const geometry::CameraIntrinsics& k) {
  double u_min = 1e30, u_max = -1e30, v_min = 1e30, v_max = -1e30;
  auto extend = [&](double u, double v) {
    const Eigen::Vector2d p = k.undistortPixel({u, v});
    u_min = std::min(u_min, p.x()), u_max = std::max(u_max, p.x());
    v_min = std::min(v_min, p.y()), v_max = std::max(v_max, p.y());
  };
  for (int i = 0; i <= 64; ++i) {
    const double a = -0.5 + (k.width) * i / 64.0, b = -0.5 + (k.height) * i / 64.0;
    extend(a, -0.5), extend(a, k.height - 0.5), extend(-0.5, b), extend(k.width - 0.5, b);
  }
  DistortionMap map;
  map.ideal = k;
  map.ideal.k1 = map.ideal.k2 = 0.0;
  const double u0 = std::floor(u_min) - 2.0, v0 = std::floor(v_min) - 2.0;
  map.ideal.width = static_cast<int>(std::ceil(u_max - u0)) + 3;
  map.ideal.height = static_cast<int>(std::ceil(v_max - v0)) + 3;
  map.ideal.cx = k.cx - u0;
  map.ideal.cy = k.cy - v0;
  const std::size_t count = static_cast<std::size_t>(k.width) * static_cast<std::size_t>(k.height);
  map.x.assign(count, 0.0f);
  map.y.assign(count, 0.0f);
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      const Eigen::Vector2d p = k.undistortPixel({static_cast<double>(u), static_cast<double>(v)});
      const std::size_t i =
          static_cast<std::size_t>(v) * static_cast<std::size_t>(k.width) + static_cast<std::size_t>(u);
      map.x[i] = static_cast<float>(p.x() - u0);
      map.y[i] = static_cast<float>(p.y() - v0);
    }
  return map;
}

void remap(const RgbImage& ideal, const DistortionMap& map, RgbImage& out) {
  const int w = out.width, h = out.height;
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * static_cast<std::size_t>(w) + static_cast<std::size_t>(u);
      const float x = std::clamp(map.x[i], 0.0f, static_cast<float>(ideal.width - 1) - 1e-3f);
      const float y = std::clamp(map.y[i], 0.0f, static_cast<float>(ideal.height - 1) - 1e-3f);
      const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
      const float fx = x - static_cast<float>(x0), fy = y - static_cast<float>(y0);
      const std::uint8_t* a = ideal.pixel(x0, y0);
      const std::uint8_t* b = ideal.pixel(x0 + 1, y0);
      const std::uint8_t* c = ideal.pixel(x0, y0 + 1);
      const std::uint8_t* d = ideal.pixel(x0 + 1, y0 + 1);
      std::uint8_t* o = out.rgb.data() + i * 3;
      for (int ch = 0; ch < 3; ++ch) {
        const float top = static_cast<float>(a[ch]) + fx * (static_cast<float>(b[ch]) - static_cast<float>(a[ch]));
        const float bottom = static_cast<float>(c[ch]) + fx * (static_cast<float>(d[ch]) - static_cast<float>(c[ch]));
        o[ch] = static_cast<std::uint8_t>(std::lround(top + fy * (bottom - top)));
      }
    }
}

}  // namespace

bool isUniform(const RgbImage& image) {
  if (image.rgb.size() < 3) return true;
  const std::uint8_t r = image.rgb[0], g = image.rgb[1], b = image.rgb[2];
  for (std::size_t i = 3; i + 2 < image.rgb.size(); i += 3)
    if (image.rgb[i] != r || image.rgb[i + 1] != g || image.rgb[i + 2] != b) return false;
  return true;
}

void RenderOptions::validate() const {
  auto fail = [](const std::string& field, double value, const std::string& accepted) {
    throw std::invalid_argument("render options: " + field + " = " + std::to_string(value) +
                                " is invalid (accepted: " + accepted + ")");
  };
  if (multisamples < 0 || multisamples > 16) fail("multisamples", multisamples, "0 to 16");
  if (!(near_m > 0.0)) fail("near_m", near_m, "> 0 m");
  if (!(far_m > near_m * 10.0)) fail("far_m", far_m, "> 10 near_m");
  conditions.validate();
}

Eigen::Matrix4d glProjection(const geometry::CameraIntrinsics& k, double near_m, double far_m) {
  // Camera frame (x right, y down, z forward) -> eye (x right, y up, -z forward):
  // x_e = x_c, y_e = -y_c, z_e = -z_c, w_clip = z_c. Window x of pixel u is
  // u + 0.5 (pixel centres), window y of row v is height - (v + 0.5).
  const double w = k.width, h = k.height;
  Eigen::Matrix4d p = Eigen::Matrix4d::Zero();
  p(0, 0) = 2.0 * k.fx / w;
  p(0, 2) = 1.0 - 2.0 * (k.cx + 0.5) / w;
  p(1, 1) = 2.0 * k.fy / h;
  p(1, 2) = 2.0 * (k.cy + 0.5) / h - 1.0;
  p(2, 2) = -(far_m + near_m) / (far_m - near_m);
  p(2, 3) = -2.0 * far_m * near_m / (far_m - near_m);
  p(3, 2) = -1.0;
  return p;
}

/// Renderers of the ground depth pass, each confined to one band of rows
/// holding Objects on screen.
constexpr int kObjectBands = 4;

struct SceneRenderer::Impl {
  geometry::CameraIntrinsics intrinsics;  ///< as requested (maybe distorted)
  geometry::CameraIntrinsics pinhole;     ///< what GL renders
  RenderOptions options;
  std::unique_ptr<OffscreenContext> context;
  vtkSmartPointer<detail::HeadlessRenderWindow> window;
  std::unique_ptr<detail::WindowBinding> binding;
  vtkSmartPointer<vtkCamera> camera;
  std::vector<vtkSmartPointer<vtkRenderer>> renderers;
  /// Every surface in one depth-tested renderer, drawn only for the range
  /// image: the layered renderers clear the depth buffer per layer (scene.hpp),
  /// so after them it holds only the last layer.
  vtkSmartPointer<vtkRenderer> depth_renderer;
  /// The ground surfaces again, depth only (a fragment of alpha 0, which
  /// VTK's blending leaves invisible), drawn just
  /// before the Objects layer, which keeps that depth buffer: a building is
  /// hidden where nearer ground is in front of it (the last pixel rows of a
  /// runway far end against a town on the horizon), instead of being drawn
  /// over every ground layer.
  ///
  /// One renderer per band of rows holding Objects on screen (objectsBands),
  /// each with its own camera, the same view as `camera`, whose scissor box is
  /// that band: the depth is read only by the Objects drawn after it and the
  /// pass leaves the colour unchanged, so confining it there (its clear too)
  /// gives the same frame. Own cameras because VTK's renderer clears and
  /// draws within its camera's scissor box (vtkCamera::SetScissorRect) and
  /// `camera` is every layer's. They share the occluder actors.
  std::vector<vtkSmartPointer<vtkRenderer>> ground_depth_renderers;
  std::vector<vtkSmartPointer<vtkCamera>> ground_depth_cameras;
  std::vector<Eigen::Vector3d> object_vertices_l;         ///< of every Objects surface
  std::vector<std::array<std::size_t, 3>> object_triangles;  ///< indices in object_vertices_l
  std::vector<vtkSmartPointer<vtkTexture>> textures;
  vtkNew<vtkUnsignedCharArray> pixels;
  std::vector<float> depth;
  std::vector<float> ray_scale;  ///< per pixel, computed at the first fog frame
  std::vector<float> range_m;    ///< of the last frame, pinhole image, rows from the top
  CameraMaps camera_maps;        ///< occluder and vignetting, computed at the first frame
  std::unique_ptr<DistortionMap> distortion;
  RgbImage ideal_frame;

  /// At most `count` window rectangles (GL pixels, from the bottom left),
  /// disjoint bands of rows, that hold every fragment of the Objects seen
  /// from `position_l` towards `focal_l` with `up`, each with a 2 px margin
  /// and clamped to the frame; the whole frame when a vertex is not in front
  /// of the near plane (its triangles are then clipped and their on-screen
  /// extent is not that of their vertices). A triangle lies inside the
  /// bounding box of its projected vertices, computed as vtkCamera builds its
  /// view (vtkPerspectiveTransform::SetupCamera); the bands are the union of
  /// those boxes' rows, the nearest merged until `count` remain, each as wide
  /// as its boxes. Seen on approach, the airport's buildings and the town
  /// beyond the runway lie in separate bands of a few tens of rows.
  std::vector<vtkRecti> objectsBands(const Eigen::Vector3d& position_l, const Eigen::Vector3d& focal_l,
                                     const Eigen::Vector3d& up, std::size_t count) const {
    const int w = pinhole.width, h = pinhole.height;
    const Eigen::Vector3d normal = (position_l - focal_l).normalized();  // eye z, backwards
    const Eigen::Vector3d side = up.cross(normal).normalized();
    const Eigen::Vector3d view_up = normal.cross(side);
    const Eigen::Matrix4d p = glProjection(pinhole, options.near_m, options.far_m);
    std::vector<Eigen::Vector2d> at(object_vertices_l.size());  // window position
    for (std::size_t i = 0; i < object_vertices_l.size(); ++i) {
      const Eigen::Vector3d d = object_vertices_l[i] - position_l;
      const Eigen::Vector4d eye(side.dot(d), view_up.dot(d), normal.dot(d), 1.0);
      if (!(-eye.z() > options.near_m)) return {vtkRecti(0, 0, w, h)};
      const Eigen::Vector4d clip = p * eye;
      at[i] = {0.5 * (clip.x() / clip.w() + 1.0) * w, 0.5 * (clip.y() / clip.w() + 1.0) * h};
    }
    struct Box {
      double x0, x1, y0, y1;
    };
    std::vector<Box> boxes;
    boxes.reserve(object_triangles.size());
    for (const auto& t : object_triangles) {
      const Eigen::Vector2d &a = at[t[0]], &b = at[t[1]], &c = at[t[2]];
      const Box box{std::min({a.x(), b.x(), c.x()}), std::max({a.x(), b.x(), c.x()}), std::min({a.y(), b.y(), c.y()}),
                    std::max({a.y(), b.y(), c.y()})};
      if (box.x1 < 0.0 || box.x0 > w || box.y1 < 0.0 || box.y0 > h) continue;  // off the frame: no fragment
      boxes.push_back(box);
    }
    std::sort(boxes.begin(), boxes.end(), [](const Box& a, const Box& b) { return a.y0 < b.y0; });
    std::vector<Box> bands;
    for (const Box& box : boxes) {
      if (!bands.empty() && box.y0 <= bands.back().y1 + 8.0) {  // overlapping or 8 rows apart: one band
        Box& band = bands.back();
        band = {std::min(band.x0, box.x0), std::max(band.x1, box.x1), band.y0, std::max(band.y1, box.y1)};
      } else {
        bands.push_back(box);
      }
    }
    while (bands.size() > count) {  // merge the two nearest neighbours
      std::size_t k = 0;
      for (std::size_t i = 1; i + 1 < bands.size(); ++i)
        if (bands[i + 1].y0 - bands[i].y1 < bands[k + 1].y0 - bands[k].y1) k = i;
      bands[k] = {std::min(bands[k].x0, bands[k + 1].x0), std::max(bands[k].x1, bands[k + 1].x1), bands[k].y0,
                  std::max(bands[k].y1, bands[k + 1].y1)};
      bands.erase(bands.begin() + static_cast<std::ptrdiff_t>(k) + 1);
    }
    auto clamp = [](double v, int size) { return static_cast<int>(std::clamp(v, 0.0, static_cast<double>(size))); };
    std::vector<vtkRecti> rects;
    for (const Box& band : bands) {
      const int left = clamp(std::floor(band.x0) - 2.0, w), right = clamp(std::ceil(band.x1) + 2.0, w);
      const int bottom = clamp(std::floor(band.y0) - 2.0, h), top = clamp(std::ceil(band.y1) + 2.0, h);
      rects.emplace_back(left, bottom, right - left, top - bottom);
    }
    return rects;
  }

  /// Range (m) along each pixel's ray from the depth buffer of the depth pass.
  void renderRange() {
    for (auto& r : renderers) r->DrawOff();
    for (auto& r : ground_depth_renderers) r->DrawOff();
    depth_renderer->DrawOn();
    window->Render();
    binding->check("rendering the depth pass");
    const int w = pinhole.width, h = pinhole.height;
    depth.resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
    const int status = window->GetZbufferData(0, 0, w - 1, h - 1, depth.data());
    binding->check("reading the depth buffer");
    depth_renderer->DrawOff();
    for (auto& r : renderers) r->DrawOn();
    for (auto& r : ground_depth_renderers) r->DrawOn();
    if (status != VTK_OK)
      throw RenderError(std::string(backendName(options.backend)) + ": reading the depth buffer failed");
    // Window depth z_w in [0, 1] -> camera-frame z (the glProjection near/far
    // mapping inverted), then along the ray through the pixel centre.
    // z_c = 2 f n / ((f + n) - (2 z_w - 1) (f - n)) = f n / (f - z_w (f - n)).
    const double n = options.near_m, f = options.far_m;
    if (ray_scale.size() != depth.size()) {  // |ray| / z_c through each pixel centre
      ray_scale.resize(depth.size());
      for (int v = 0; v < h; ++v)
        for (int u = 0; u < w; ++u) {
          const double x = (u - pinhole.cx) / pinhole.fx, y = (v - pinhole.cy) / pinhole.fy;
          ray_scale[static_cast<std::size_t>(v) * static_cast<std::size_t>(w) + static_cast<std::size_t>(u)] =
              static_cast<float>(std::sqrt(1.0 + x * x + y * y));
        }
    }
    range_m.resize(depth.size());
    for (int v = 0; v < h; ++v) {
      const float* row =
          depth.data() + static_cast<std::size_t>(h - 1 - v) * static_cast<std::size_t>(w);  // GL rows bottom up
      const std::size_t start = static_cast<std::size_t>(v) * static_cast<std::size_t>(w);
      for (int u = 0; u < w; ++u) {
        const double z_window = row[u];
        const std::size_t i = start + static_cast<std::size_t>(u);
        // Nothing drawn (the cleared depth): sky.
        range_m[i] = z_window >= 1.0 ? std::numeric_limits<float>::infinity()
                                     : static_cast<float>(f * n / (f - z_window * (f - n))) * ray_scale[i];
      }
    }
  }
};

SceneRenderer::SceneRenderer(const Scene& scene, const geometry::CameraIntrinsics& intrinsics,
                             const RenderOptions& options)
    : impl_(std::make_unique<Impl>()) {
  intrinsics.validate();
  options.validate();
  Impl& m = *impl_;
  m.intrinsics = intrinsics;
  m.options = options;
  m.pinhole = intrinsics;
  if (intrinsics.hasDistortion()) {
    m.distortion = std::make_unique<DistortionMap>(makeDistortionMap(intrinsics));
    m.pinhole = m.distortion->ideal;
  }
  m.context = std::make_unique<OffscreenContext>(options.backend, m.pinhole.width, m.pinhole.height);

  m.window = vtkSmartPointer<detail::HeadlessRenderWindow>::New();
  m.binding = std::make_unique<detail::WindowBinding>(*m.context, *m.window);
  m.window->SetSize(m.pinhole.width, m.pinhole.height);
  m.window->SetMultiSamples(options.multisamples > 1 ? options.multisamples : 0);
  m.window->SetNumberOfLayers(kLayerCount);
  m.window->SwapBuffersOff();  // read back from VTK's render framebuffer; no display
  m.binding->initialise();
  if (options.multisamples > 1) {
    // VTK clamps a request beyond the implementation's limit without a word
    // (llvmpipe: 4, so --msaa 8 rendered 4x frames).
    GLint max_samples = 0;
    glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
    if (options.multisamples > max_samples)
      throw RenderOptionError(std::string(backendName(options.backend)) + ": multisamples = " +
                        std::to_string(options.multisamples) + " is more than this OpenGL implementation offers (" +
                        std::to_string(max_samples) + "; accepted: 0, or 2 to " + std::to_string(max_samples) + ")");
  }

  m.camera = vtkSmartPointer<vtkCamera>::New();
  vtkNew<vtkMatrix4x4> projection;
  const Eigen::Matrix4d p = glProjection(m.pinhole, options.near_m, options.far_m);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) projection->SetElement(i, j, p(i, j));
  m.camera->SetExplicitProjectionTransformMatrix(projection);
  m.camera->UseExplicitProjectionTransformMatrixOn();

  const bool has_objects = std::any_of(scene.surfaces.begin(), scene.surfaces.end(), [](const Surface& s) {
    return s.layer == Layer::Objects && !s.triangles.empty();
  });
  for (int layer = 0; layer < kLayerCount; ++layer) {
    if (layer == static_cast<int>(Layer::Objects) && has_objects) {
      // Same layer, added first: drawn first, clear the depth buffer and
      // write the ground's depth without colour, both within the bands of
      // the Objects on screen (ground_depth_renderers).
      for (int band = 0; band < kObjectBands; ++band) {
        auto camera = vtkSmartPointer<vtkCamera>::New();
        camera->SetExplicitProjectionTransformMatrix(projection);
        camera->UseExplicitProjectionTransformMatrixOn();
        auto renderer = vtkSmartPointer<vtkRenderer>::New();
        renderer->SetLayer(layer);
        renderer->SetActiveCamera(camera);
        renderer->InteractiveOff();
        renderer->AutomaticLightCreationOff();
        m.window->AddRenderer(renderer);
        m.ground_depth_cameras.push_back(camera);
        m.ground_depth_renderers.push_back(renderer);
      }
    }
    auto renderer = vtkSmartPointer<vtkRenderer>::New();
    if (layer == static_cast<int>(Layer::Objects) && has_objects) renderer->PreserveDepthBufferOn();
    renderer->SetLayer(layer);
    renderer->SetActiveCamera(m.camera);
    renderer->InteractiveOff();
    renderer->AutomaticLightCreationOff();
    if (layer == 0) {
      renderer->SetBackground(scene.sky_horizon.r, scene.sky_horizon.g, scene.sky_horizon.b);
      renderer->SetBackground2(scene.sky_zenith.r, scene.sky_zenith.g, scene.sky_zenith.b);
      renderer->GradientBackgroundOn();
    }
    drawWithoutBlending(*renderer, *m.window);  // not the ground depth pass, which relies on it
    m.window->AddRenderer(renderer);
    m.renderers.push_back(renderer);
  }
  for (const auto& t : scene.textures) m.textures.push_back(makeTexture(t));
  const bool fog = options.conditions.hasFog();
  if (fog) {
    m.depth_renderer = vtkSmartPointer<vtkRenderer>::New();
    m.depth_renderer->SetLayer(0);
    m.depth_renderer->SetActiveCamera(m.camera);
    m.depth_renderer->InteractiveOff();
    m.depth_renderer->AutomaticLightCreationOff();
    m.depth_renderer->DrawOff();
    m.window->AddRenderer(m.depth_renderer);
  }
  for (const auto& surface : scene.surfaces) {
    if (surface.triangles.empty()) continue;
    const vtkSmartPointer<vtkActor> actor = makeActor(surface, m.textures);
    if (surface.layer == Layer::Objects) {
      const std::size_t first = m.object_vertices_l.size();
      m.object_vertices_l.insert(m.object_vertices_l.end(), surface.vertices_l.begin(), surface.vertices_l.end());
      for (const auto& t : surface.triangles)
        m.object_triangles.push_back({first + static_cast<std::size_t>(t[0]), first + static_cast<std::size_t>(t[1]),
                                      first + static_cast<std::size_t>(t[2])});
    }
    m.renderers[static_cast<std::size_t>(surface.layer)]->AddActor(actor);
    if (!m.ground_depth_renderers.empty() && surface.layer != Layer::Objects) {
      // Same geometry, untextured, depth only. Its own mapper: a mapper shared
      // by a textured and an untextured actor in one frame loses the texture.
      vtkNew<vtkPolyDataMapper> mapper;
      mapper->SetInputData(vtkPolyData::SafeDownCast(actor->GetMapper()->GetInputDataObject(0, 0)));
      mapper->StaticOn();
      mapper->ScalarVisibilityOff();
      vtkNew<vtkActor> occluder;
      occluder->SetMapper(mapper);
      occluder->GetProperty()->LightingOff();
      // Black with an alpha of 1e-6: VTK discards fragments of alpha 0 (the
      // depth would go with them), its blending leaves the layers' colour
      // unchanged to within 3e-4 of a digital number, and the depth is written.
      occluder->GetShaderProperty()->AddFragmentShaderReplacement(
          "//VTK::Light::Impl", false, "//VTK::Light::Impl\n  fragOutput0 = vec4(0.0, 0.0, 0.0, 1.0e-6);\n", false);
      for (auto& r : m.ground_depth_renderers) r->AddActor(occluder);
    }
    if (fog) {
      vtkNew<vtkActor> depth_actor;  // same geometry, untextured
      depth_actor->SetMapper(actor->GetMapper());
      depth_actor->GetProperty()->LightingOff();
      m.depth_renderer->AddActor(depth_actor);
    }
  }
}

SceneRenderer::~SceneRenderer() {
  // VTK releases its GL resources with the context current.
  if (impl_ && impl_->context) {
    impl_->context->makeCurrent();
    impl_->renderers.clear();
    impl_->depth_renderer = nullptr;
    impl_->ground_depth_renderers.clear();
    impl_->ground_depth_cameras.clear();
    impl_->window->Finalize();
    impl_->window = nullptr;
  }
}

RgbImage SceneRenderer::render(const geometry::CameraPose& pose, std::uint64_t frame) {
  RgbImage out;
  render(pose, out, frame);
  return out;
}

void SceneRenderer::render(const geometry::CameraPose& pose, RgbImage& out, std::uint64_t frame) {
  Impl& m = *impl_;
  m.binding->makeCurrent();
  const Eigen::Vector3d axis = pose.C_c2l.col(2);
  const Eigen::Vector3d up = -pose.C_c2l.col(1);
  const Eigen::Vector3d focal = pose.position_l + axis * 100.0;
  auto aim = [&](vtkCamera& camera) {
    camera.SetPosition(pose.position_l.data());
    camera.SetFocalPoint(focal.data());
    camera.SetViewUp(up.data());
  };
  aim(*m.camera);
  if (!m.ground_depth_cameras.empty()) {  // the bands move with the camera: set for each frame
    const std::vector<vtkRecti> bands = m.objectsBands(pose.position_l, focal, up, m.ground_depth_cameras.size());
    for (std::size_t i = 0; i < m.ground_depth_cameras.size(); ++i) {
      vtkCamera& camera = *m.ground_depth_cameras[i];
      aim(camera);
      camera.SetScissorRect(i < bands.size() ? bands[i] : vtkRecti(0, 0, 0, 0));  // empty: nothing drawn
      camera.SetUseScissor(true);
    }
  }
  if (m.options.conditions.hasFog()) m.renderRange();
  m.window->Render();
  m.binding->check("rendering");

  const int w = m.pinhole.width, h = m.pinhole.height;
  const int status = m.window->GetPixelData(0, 0, w - 1, h - 1, /*front=*/0, m.pixels, 0);
  if (status != VTK_OK || m.pixels->GetNumberOfValues() != 3L * w * h)
    throw RenderError(std::string(backendName(m.options.backend)) + ": reading the frame back failed " +
                      std::to_string(status) + " " + std::to_string(glGetError()));
  m.binding->check("reading back");
  RgbImage& target = m.distortion ? m.ideal_frame : out;
  target.width = w;
  target.height = h;
  target.rgb.resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 3);
  const std::uint8_t* source = m.pixels->GetPointer(0);
  const std::size_t row = static_cast<std::size_t>(w) * 3;
  for (int y = 0; y < h; ++y)  // GL rows run bottom up
    std::memcpy(target.rgb.data() + static_cast<std::size_t>(y) * row,
                source + static_cast<std::size_t>(h - 1 - y) * row, row);
  // Tested before the conditions: dense fog may legitimately leave a uniform frame.
  if (m.options.reject_uniform && isUniform(target)) {
    const std::uint8_t* p = target.rgb.data();
    throw RenderError(std::string(backendName(m.options.backend)) + ": the rendered frame is uniform (every pixel " +
                      std::to_string(p[0]) + "," + std::to_string(p[1]) + "," + std::to_string(p[2]) +
                      "): no working OpenGL, or nothing in view");
  }
  // Fog where the range is known (the pinhole image), then the lens distortion.
  if (m.options.conditions.hasFog()) applyFog(target, m.range_m, m.options.conditions);
  if (m.distortion) {
    out.width = m.intrinsics.width;
    out.height = m.intrinsics.height;
    out.rgb.resize(static_cast<std::size_t>(out.width) * static_cast<std::size_t>(out.height) * 3);
    remap(m.ideal_frame, *m.distortion, out);
  }
  if (m.camera_maps.width != out.width || m.camera_maps.height != out.height)
    m.camera_maps = cameraMaps(m.options.conditions, out.width, out.height);
  applySensorEffects(out, m.options.conditions, frame, &m.camera_maps);
}

const std::vector<float>& SceneRenderer::rangeImage() const {
  return impl_->range_m;
}

const geometry::CameraIntrinsics& SceneRenderer::intrinsics() const {
  return impl_->intrinsics;
}
const OffscreenContext& SceneRenderer::context() const {
  return *impl_->context;
}

}  // namespace hybridnav::render
