#include "svg_plot.hpp"

#include <fmt/format.h>

#include <iterator>

#include "steadyfeed/io/setpoint_writer.hpp"
#include "svg_writer.hpp"

namespace steadyfeed::cli {

std::array<std::string, 3> joint_names(const std::string& label) {
  const std::size_t space = label.find_last_of(' ');
  const std::string last = space == std::string::npos ? label : label.substr(space + 1);
  std::array<std::string, 3> out;
  std::size_t from = 0;
  for (std::size_t k = 0; k < 3; ++k) {
    const std::size_t slash = last.find('/', from);
    if ((slash == std::string::npos) != (k == 2)) return {"1", "2", "3"};
    out[k] = last.substr(from, slash == std::string::npos ? std::string::npos : slash - from);
    if (out[k].empty()) return {"1", "2", "3"};
    from = slash + 1;
  }
  return out;
}

void write_svg(const std::string& path, const PlotCollector& c, const PlotContext& ctx) {
  std::string body;
  body.reserve(1 << 20);
  double y = 100;
  y = c.selection().view == PlotView::layers ? draw_layers_panel(body, c, y)
                                             : draw_path_panel(body, c, y);
  y = draw_speed_panel(body, c, ctx, y);
  y = draw_acceleration_panel(body, c, ctx, y);
  y = draw_jerk_panel(body, c, ctx, y);
  y = draw_summary_panel(body, c, ctx, y);

  std::string svg;
  fmt::format_to(std::back_inserter(svg),
                 "<?xml version='1.0' encoding='UTF-8'?>\n"
                 "<svg xmlns='http://www.w3.org/2000/svg' width='{0}' height='{1:.0f}' "
                 "viewBox='0 0 {0} {1:.0f}' font-family='sans-serif'>\n"
                 "<rect width='100%' height='100%' fill='white'/>\n",
                 svg::width, y);
  svg::text(svg, svg::margin, 30, 18, ctx.title);
  svg::text(svg, svg::margin, 52, 14, describe(c.selection(), c.layer(), c.layer_z()), "start",
            "#333");
  svg += body;
  svg += "</svg>\n";
  FileOutput file(path);
  file.write(svg.data(), svg.size());
  file.close();
}

}  // namespace steadyfeed::cli
