#pragma once
/// \file
/// An OpenGL 3.2 core context with no X display and no GPU: OSMesa (the
/// default) or EGL on Mesa's surfaceless platform, selected at run time.
///
/// VTK 9.1 on Debian loads the GL entry points through GLEW, which asks glvnd's
/// GLX for them; glvnd has no current context under OSMesa, so its pointers are
/// no-ops and frames come out black. This library therefore provides
/// glXGetProcAddressARB itself and answers with the entry points of the
/// backend whose context is current (OSMesaGetProcAddress or eglGetProcAddress).
/// For the same reason libOSMesa must precede libOpenGL/libGLX in the link; the
/// CMake target takes care of both.
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

namespace hybridnav::render {

/// Any failure of the offscreen rendering path (no GL, failed context, blank frame).
class RenderError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A rendering option the OpenGL implementation cannot honour (more
/// multisamples than it offers): the caller's choice, not a failure.
class RenderOptionError : public RenderError {
 public:
  using RenderError::RenderError;
};

enum class Backend { OSMesa, Egl };

/// Parses "osmesa" or "egl"; std::nullopt otherwise.
std::optional<Backend> parseBackend(const std::string& text);
const char* backendName(Backend backend);

class OffscreenContext {
 public:
  /// Creates the context and its width x height colour (RGBA8) and depth
  /// (24 bit) buffers. Throws RenderError with a one-line cause on failure.
  OffscreenContext(Backend backend, int width, int height);
  ~OffscreenContext();
  OffscreenContext(const OffscreenContext&) = delete;
  OffscreenContext& operator=(const OffscreenContext&) = delete;

  void makeCurrent();
  bool isCurrent() const;
  Backend backend() const;
  int width() const;
  int height() const;
  /// GL_RENDERER and GL_VERSION of the context, e.g. "llvmpipe (LLVM 15.0.6, 256 bits), 4.5 (Core Profile)
  /// Mesa 22.3.6".
  const std::string& description() const;

  /// Whether a backend can create a context on this machine (tries once, small size).
  static bool available(Backend backend, std::string* reason = nullptr);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hybridnav::render
