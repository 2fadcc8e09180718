#include "plot_selection.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <limits>

#include "steadyfeed/plan/error.hpp"

namespace steadyfeed::cli {

namespace {

[[noreturn]] void usage(const std::string& message) {
  throw Error(ErrorKind::usage, message);
}

// A whole-string number, or nothing.
std::optional<double> number(const std::string& text) {
  if (text.empty()) return std::nullopt;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &end);
  if (errno != 0 || end != text.c_str() + text.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

}  // namespace

PlotSelection parse_plot_selection(const std::string& layer, const std::string& time,
                                   const std::string& view) {
  PlotSelection s;
  if (view == "xz")
    s.view = PlotView::xz;
  else if (view == "layers")
    s.view = PlotView::layers;
  else if (!view.empty() && view != "xy")
    usage("--plot-view must be xy, xz or layers, not '" + view + "'");
  if (!layer.empty()) {
    if (layer.rfind("z=", 0) == 0) {
      s.layer_z = number(layer.substr(2));
      if (!s.layer_z) usage("--plot-layer z=Z needs a number in mm, not '" + layer + "'");
    } else {
      const std::optional<double> v = number(layer);
      if (!v || *v < 0 || *v != std::floor(*v))
        usage("--plot-layer takes a layer index (0, 1, ...) or z=Z [mm], not '" + layer + "'");
      s.layer_index = static_cast<long>(*v);
    }
  }
  if (!time.empty()) {
    const std::size_t colon = time.find(':');
    if (colon == std::string::npos) usage("--plot-time takes T0:T1 [s], not '" + time + "'");
    const std::string a = time.substr(0, colon), b = time.substr(colon + 1);
    const std::optional<double> t0 = number(a), t1 = number(b);
    if ((!a.empty() && !t0) || (!b.empty() && !t1))
      usage("--plot-time takes T0:T1 [s], not '" + time + "'");
    s.time = {t0.value_or(0.0), t1.value_or(std::numeric_limits<double>::infinity())};
    if (!(s.time->second > s.time->first)) usage("--plot-time needs T1 > T0, not '" + time + "'");
  }
  if (s.time && (s.layer_index || s.layer_z))
    usage("--plot-layer and --plot-time cannot be combined");
  if (s.view == PlotView::layers && (s.layer_index || s.layer_z))
    usage("--plot-view layers shows a panel per layer; it cannot be combined with --plot-layer");
  return s;
}

std::string describe(const PlotSelection& s, long layer, double layer_z) {
  const std::string view = s.view == PlotView::xz       ? ", seen from the front (XZ)"
                           : s.view == PlotView::layers ? ", layer by layer (XY)"
                                                        : "";
  if (s.layer_index || s.layer_z) {
    if (layer < 0)
      return s.layer_z ? fmt::format("no layer at z = {:g} mm", *s.layer_z)
                       : fmt::format("no layer {} (the print has fewer)", *s.layer_index);
    return fmt::format("layer {} (z = {:g} mm){}", layer, layer_z, view);
  }
  if (s.time) return fmt::format("t = {:g} .. {:g} s{}", s.time->first, s.time->second, view);
  return "whole print" + view;
}

}  // namespace steadyfeed::cli
