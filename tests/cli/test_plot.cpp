// End-to-end tests of planner_cli --plot on a slicer file of the corpus. Checked against
// independent computations: the extruded bounding box and the layers from a naive reading of
// the G-code, the peaks from the --report JSON, the pictures from rsvg-convert and a real browser
// (headless Chromium). STEADYFEED_LONG_TESTS adds every slicer file of the corpus.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "cli_fixtures.hpp"
#include "png_rows.hpp"

namespace {

namespace fs = std::filesystem;
using steadyfeed::test::distinct_png_rows;
using steadyfeed::test::read_file;

const std::string cli = PLANNER_CLI;
const fs::path corpus = STEADYFEED_CORPUS_DIR;
const fs::path benchy = corpus / "slicer/gcode-preview/benchy.gcode";

fs::path scratch() {
  return steadyfeed::test::scratch_dir("steadyfeed_test_plot");
}

steadyfeed::test::CliResult run(const std::string& args) {
  return steadyfeed::test::run_cli(cli, args, scratch());
}

std::string sh_quote(const fs::path& p) {
  return "'" + p.string() + "'";
}

// One extruding G0/G1 move of a naive reading: XY motion with E increasing [mm].
struct Extrusion {
  Eigen::Vector3d from, to;
};

// The extruding moves of a G0/G1 file (G90/G91, M82/M83, G92 E), shifted by `shift`; no arcs.
std::vector<Extrusion> naive_extrusions(const fs::path& file, const Eigen::Vector3d& shift) {
  std::ifstream in(file);
  std::vector<Extrusion> out;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  double e = 0;
  bool absolute = true, absolute_e = true;
  for (std::string line; std::getline(in, line);) {
    line = line.substr(0, line.find(';'));
    std::map<char, double> w;
    for (std::size_t i = 0; i < line.size(); ++i) {
      if (!std::isalpha(static_cast<unsigned char>(line[i]))) continue;
      char* end = nullptr;
      const double v = std::strtod(line.c_str() + i + 1, &end);
      if (end == line.c_str() + i + 1) continue;
      w[static_cast<char>(std::toupper(static_cast<unsigned char>(line[i])))] = v;
      i = static_cast<std::size_t>(end - line.c_str()) - 1;
    }
    if (w.count('M')) {
      if (w['M'] == 82) absolute_e = true;
      if (w['M'] == 83) absolute_e = false;
      continue;
    }
    if (!w.count('G')) continue;
    const int g = static_cast<int>(w['G']);
    if (g == 90) absolute = true;
    if (g == 91) absolute = false;
    if (g == 92 && w.count('E')) e = w['E'];
    if (g != 0 && g != 1) continue;
    Eigen::Vector3d q = p;
    const char axes[3] = {'X', 'Y', 'Z'};
    for (int k = 0; k < 3; ++k)
      if (w.count(axes[k])) q(k) = absolute ? w[axes[k]] : q(k) + w[axes[k]];
    double de = 0;
    if (w.count('E')) {
      de = absolute_e ? w['E'] - e : w['E'];
      e = absolute_e ? w['E'] : e + w['E'];
    }
    if (de > 0 && (q - p).head<2>().norm() > 0) out.push_back({p + shift, q + shift});
    p = q;
  }
  return out;
}

// XY bounding box of moves: x_lo, x_hi, y_lo, y_hi [mm].
std::array<double, 4> bounding_box(const std::vector<Extrusion>& moves) {
  std::array<double, 4> b{INFINITY, -INFINITY, INFINITY, -INFINITY};
  for (const Extrusion& m : moves)
    for (const Eigen::Vector3d& p : {m.from, m.to}) {
      b[0] = std::min(b[0], p.x()), b[1] = std::max(b[1], p.x());
      b[2] = std::min(b[2], p.y()), b[3] = std::max(b[3], p.y());
    }
  return b;
}

// The naive layers: a new one wherever an extruding move leaves the z of the one before.
std::vector<std::vector<Extrusion>> naive_layers(const std::vector<Extrusion>& moves) {
  std::vector<std::vector<Extrusion>> layers;
  for (const Extrusion& m : moves) {
    if (layers.empty() || std::fabs(m.to.z() - layers.back().back().to.z()) > 1e-6)
      layers.emplace_back();
    layers.back().push_back(m);
  }
  return layers;
}

// The numbers of attribute `name` of the element with id `id`.
std::vector<double> attribute(const std::string& svg, const std::string& id,
                              const std::string& name) {
  const std::size_t at = svg.find("id='" + id + "'");
  if (at == std::string::npos) return {};
  const std::size_t end = svg.find('>', at);
  const std::size_t a = svg.find(name + "='", at);
  if (a == std::string::npos || a > end) return {};
  std::vector<double> out;
  const char* p = svg.c_str() + a + name.size() + 2;
  for (char* next = nullptr;; p = next) {
    const double v = std::strtod(p, &next);
    if (next == p) break;
    out.push_back(v);
  }
  return out;
}

// The y coordinates of the "M x y V y" bars of the k-th <path> after the element `id` [px].
std::vector<double> bar_ys(const std::string& svg, const std::string& id, int k) {
  std::size_t at = svg.find("id='" + id + "'");
  for (int i = 0; i <= k; ++i) at = svg.find("<path", at + 1);
  const std::size_t d = svg.find(" d='", at) + 4, end = svg.find('\'', d);
  const std::string text = svg.substr(d, end - d);
  std::vector<double> ys;
  static const std::regex bar("M[-0-9.]+ ([-0-9.]+)V([-0-9.]+)");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), bar); it != std::sregex_iterator();
       ++it) {
    ys.push_back(std::stod((*it)[1])), ys.push_back(std::stod((*it)[2]));
  }
  return ys;
}

// Renders `svg` to `png` with rsvg-convert or headless Chromium; true when it worked.
bool render(const fs::path& svg, const fs::path& png, bool browser) {
  const std::string cmd = browser
                              ? "chromium --headless --disable-gpu --no-sandbox --hide-scrollbars "
                                "--user-data-dir=" +
                                    sh_quote(scratch() / "chromium") +
                                    " --window-size=1000,1950 --screenshot=" + sh_quote(png) + " " +
                                    sh_quote("file://" + svg.string()) + " >/dev/null 2>&1"
                              : "rsvg-convert -o " + sh_quote(png) + " " + sh_quote(svg);
  return std::system(cmd.c_str()) == 0 && fs::exists(png);
}

class Plot : public ::testing::Test {
 protected:
  // One planned run of benchy on a Cartesian machine with its report and plot.
  static void SetUpTestSuite() {
    const fs::path dir = scratch();
    const auto r = run(sh_quote(benchy) + " --set machine.kinematics=cartesian --format bin -o " +
                       sh_quote(dir / "b.bin") + " --report " + sh_quote(dir / "b.json") +
                       " --plot " + sh_quote(dir / "b.svg"));
    ASSERT_EQ(r.code, 0) << r.err;
    svg_ = new std::string(read_file(dir / "b.svg"));
    report_ = new nlohmann::json(nlohmann::json::parse(read_file(dir / "b.json")));
  }
  static void TearDownTestSuite() {
    delete svg_;
    delete report_;
  }
  static std::string* svg_;
  static nlohmann::json* report_;
};
std::string* Plot::svg_ = nullptr;
nlohmann::json* Plot::report_ = nullptr;

TEST_F(Plot, FrameHoldsTheExtrusionAndNotTheTravels) {
  const std::array<double, 4> box = bounding_box(naive_extrusions(benchy, {0, 0, 0}));
  const std::vector<double> frame = attribute(*svg_, "path-panel", "data-frame");
  const std::vector<double> drawn = attribute(*svg_, "path-panel", "data-extruded");
  ASSERT_EQ(frame.size(), 4u);
  ASSERT_EQ(drawn.size(), 4u);
  EXPECT_LE(frame[0], box[0]);
  EXPECT_GE(frame[1], box[1]);
  EXPECT_LE(frame[2], box[2]);
  EXPECT_GE(frame[3], box[3]);
  // Tight in the dimension that sets the scale (the travels to the park position do not count).
  const bool tight_x = frame[1] - frame[0] <= 1.07 * (box[1] - box[0]) + 1.1;
  const bool tight_y = frame[3] - frame[2] <= 1.07 * (box[3] - box[2]) + 1.1;
  EXPECT_TRUE(tight_x || tight_y) << frame[0] << " " << frame[1] << " " << frame[2] << " "
                                  << frame[3];
  // The planned extrusion lies inside the G-code's (blends cut corners inward).
  EXPECT_GE(drawn[0], box[0] - 1e-6);
  EXPECT_LE(drawn[1], box[1] + 1e-6);
  EXPECT_GE(drawn[2], box[2] - 1e-6);
  EXPECT_LE(drawn[3], box[3] + 1e-6);
}

TEST_F(Plot, EnvelopesReachTheReportsPeaks) {
  const nlohmann::json& totals = (*report_)["totals"];
  const std::vector<double> qdd = attribute(*svg_, "acceleration-panel", "data-peak-qdd");
  ASSERT_EQ(qdd.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k)
    EXPECT_EQ(qdd[k], totals["peak_joint_acceleration_mm_s2"][k].get<double>()) << k;
  double v_peak = 0;
  for (const auto& r : (*report_)["runs"])
    v_peak = std::max(v_peak, r["peak_speed_mm_s"].get<double>());
  EXPECT_EQ(attribute(*svg_, "speed-panel", "data-peak-speed").at(0), v_peak);

  // The drawn bars reach the peaks, within a pixel: y = p_lo + (v - lo) / (hi - lo) (p_hi - p_lo).
  const auto value = [](const std::vector<double>& axis, double y) {
    return axis[0] + (y - axis[2]) / (axis[3] - axis[2]) * (axis[1] - axis[0]);
  };
  const std::vector<double> a_axis = attribute(*svg_, "acceleration-panel", "data-axis");
  ASSERT_EQ(a_axis.size(), 4u);
  const double a_px = (a_axis[1] - a_axis[0]) / std::fabs(a_axis[3] - a_axis[2]);
  for (int k = 0; k < 3; ++k) {
    const std::vector<double> ys = bar_ys(*svg_, "acceleration-panel", k);
    ASSERT_FALSE(ys.empty());
    const auto [lo, hi] = std::minmax_element(ys.begin(), ys.end());
    const double reach = std::max(value(a_axis, *lo), -value(a_axis, *hi));
    EXPECT_NEAR(reach, qdd[static_cast<std::size_t>(k)], a_px) << "joint " << k;
  }
  const std::vector<double> v_axis = attribute(*svg_, "speed-panel", "data-axis");
  const std::vector<double> vs = bar_ys(*svg_, "speed-panel", 0);
  ASSERT_FALSE(vs.empty());
  EXPECT_NEAR(value(v_axis, *std::min_element(vs.begin(), vs.end())), v_peak,
              (v_axis[1] - v_axis[0]) / std::fabs(v_axis[3] - v_axis[2]));
  // The histogram counts the extruded length the report gives.
  EXPECT_NEAR(attribute(*svg_, "histogram", "data-extruded-mm").at(0),
              totals["extrusion_length_mm"].get<double>(),
              1e-3 * totals["extrusion_length_mm"].get<double>());
}

TEST_F(Plot, DipsCarryTheirGcodeLine) {
  const std::regex dip("<circle class='dip'[^>]*><title>line ([0-9]+): ");
  std::set<std::size_t> report_lines;
  for (const auto& r : (*report_)["runs"])
    for (const auto& d : r["speed_dips"]) report_lines.insert(d["line"].get<std::size_t>());
  std::size_t marks = 0;
  for (auto it = std::sregex_iterator(svg_->begin(), svg_->end(), dip);
       it != std::sregex_iterator(); ++it, ++marks)
    EXPECT_TRUE(report_lines.count(std::stoul((*it)[1]))) << (*it)[1];
  EXPECT_GT(marks, 10u);
}

TEST_F(Plot, SizeBoundAndRendersInRsvgAndChromium) {
  EXPECT_LT(svg_->size(), 2u << 20);
  const fs::path dir = scratch();
  for (bool browser : {false, true}) {
    const fs::path png = dir / (browser ? "b_chromium.png" : "b_rsvg.png");
    const auto start = std::chrono::steady_clock::now();
    ASSERT_TRUE(render(dir / "b.svg", png, browser)) << (browser ? "chromium" : "rsvg-convert");
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 30);
    EXPECT_GT(distinct_png_rows(png), 400u) << png;
  }
}

TEST(PlotSelection, LayerShowsOnlyThatLayersZ) {
  const std::vector<std::vector<Extrusion>> layers =
      naive_layers(naive_extrusions(benchy, {0, 0, 0}));
  ASSERT_GT(layers.size(), 41u);
  const std::vector<Extrusion>& layer = layers[40];
  const double z = layer.front().to.z();
  const std::array<double, 4> box = bounding_box(layer);
  const fs::path dir = scratch();
  for (const std::string& pick : {std::string("40"), "z=" + std::to_string(z)}) {
    const fs::path svg = dir / "layer.svg";
    const auto r =
        run(sh_quote(benchy) + " --set machine.kinematics=cartesian --format bin -o " +
            sh_quote(dir / "l.bin") + " --plot " + sh_quote(svg) + " --plot-layer " + pick);
    ASSERT_EQ(r.code, 0) << r.err;
    const std::string text = read_file(svg);
    const std::vector<double> zs = attribute(text, "path-panel", "data-z");
    ASSERT_EQ(zs.size(), 2u);
    EXPECT_NEAR(zs[0], z, 1e-9) << pick;
    EXPECT_NEAR(zs[1], z, 1e-9) << pick;
    EXPECT_NE(text.find("layer 40 (z = "), std::string::npos) << pick;
    const std::vector<double> frame = attribute(text, "path-panel", "data-frame");
    const std::vector<double> drawn = attribute(text, "path-panel", "data-extruded");
    ASSERT_EQ(frame.size(), 4u);
    EXPECT_LE(frame[0], box[0]);
    EXPECT_GE(frame[1], box[1]);
    EXPECT_LE(frame[2], box[2]);
    EXPECT_GE(frame[3], box[3]);
    EXPECT_GE(drawn[0], box[0] - 1e-6);
    EXPECT_LE(drawn[1], box[1] + 1e-6);
    EXPECT_GE(drawn[2], box[2] - 1e-6);
    EXPECT_LE(drawn[3], box[3] + 1e-6);
    ASSERT_TRUE(render(svg, dir / "layer.png", false));
    EXPECT_GT(distinct_png_rows(dir / "layer.png"), 400u);
  }
}

// A vase-mode spiral is one extrusion run rising all the way: one layer, not one per tick.
TEST(PlotSelection, SpiralIsOneLayer) {
  const fs::path dir = scratch();
  {
    std::ofstream list(dir / "spiral.xyz");
    for (int i = 0; i < 2000; ++i) {
      const double a = 2 * M_PI * i / 200.0;
      list << 30 * std::cos(a) << ' ' << 30 * std::sin(a) << ' ' << 0.2 + 0.02 * i / 200.0 << '\n';
    }
  }
  const fs::path svg = dir / "spiral.svg";
  const auto r = run(sh_quote(dir / "spiral.xyz") + " --format bin -o " + sh_quote(dir / "s.bin") +
                     " --plot " + sh_quote(svg));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(read_file(svg).find("layers in the print: 1<"), std::string::npos);
}

TEST(PlotSelection, TimeWindowAndFrontView) {
  const fs::path dir = scratch();
  const fs::path svg = dir / "window.svg";
  const auto r =
      run(sh_quote(benchy) + " --translate -90,-90,0 --format bin -o " + sh_quote(dir / "w.bin") +
          " --plot " + sh_quote(svg) + " --plot-time 600:660 --plot-view xz");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string text = read_file(svg);
  EXPECT_NE(text.find("t = 600 .. 660 s, seen from the front (XZ)"), std::string::npos);
  const std::vector<double> zs = attribute(text, "path-panel", "data-z");
  const std::vector<double> drawn = attribute(text, "path-panel", "data-extruded");
  ASSERT_EQ(zs.size(), 2u);
  ASSERT_EQ(drawn.size(), 4u);
  // From the front the panel's vertical axis is z.
  EXPECT_DOUBLE_EQ(drawn[2], zs[0]);
  EXPECT_DOUBLE_EQ(drawn[3], zs[1]);
  for (bool browser : {false, true}) {
    const fs::path png = dir / (browser ? "w_chromium.png" : "w_rsvg.png");
    ASSERT_TRUE(render(svg, png, browser));
    EXPECT_GT(distinct_png_rows(png), 400u);
  }
  EXPECT_EQ(run(sh_quote(benchy) + " -o /dev/null --plot x.svg --plot-time 5").code, 2);
  EXPECT_EQ(run(sh_quote(benchy) + " -o /dev/null --plot x.svg --plot-layer -1").code, 2);
}

// One panel of the layers view, as drawn.
struct LayerPanel {
  std::vector<double> layer, z, frame, box;  // data-* attributes
  std::string label;                         // the text above it
  std::vector<Eigen::Vector2d> points;       // vertices of its extrusion paths [mm]
};

// The numbers of attribute `name` in the tag that starts `tag`.
std::vector<double> tag_numbers(const std::string& tag, const std::string& name) {
  const std::size_t a = tag.find(name + "='"), end = tag.find('>');
  if (a == std::string::npos || a > end) return {};
  std::vector<double> out;
  const char* p = tag.c_str() + a + name.size() + 2;
  for (char* next = nullptr;; p = next) {
    const double v = std::strtod(p, &next);
    if (next == p) break;
    out.push_back(v);
  }
  return out;
}

// The panels of a layers view, each with its extrusion vertices mapped back to mm through its
// frame and box.
std::vector<LayerPanel> layer_panels(const std::string& svg) {
  std::vector<LayerPanel> panels;
  const std::string start = "<g class='layer-panel'";
  for (std::size_t at = svg.find(start); at != std::string::npos; at = svg.find(start, at + 1)) {
    const std::string part = svg.substr(at, svg.find("</g>\n</g>\n", at) - at);
    LayerPanel p{tag_numbers(part, "data-layer"),
                 tag_numbers(part, "data-z"),
                 tag_numbers(part, "data-frame"),
                 tag_numbers(part, "data-box"),
                 "",
                 {}};
    // Plain finds, not std::regex: libstdc++'s matcher recurses once per character a [^']*
    // takes, which overflows the stack on a long path under ASan.
    for (std::size_t t = part.find("<text"); t != std::string::npos && p.label.empty();
         t = part.find("<text", t + 1)) {
      const std::size_t open = part.find('>', t);
      if (open == std::string::npos || part.compare(open + 1, 6, "layer ") != 0) continue;
      p.label = part.substr(open + 1, part.find('<', open) - (open + 1));
    }
    if (p.frame.size() != 4 || p.box.size() != 4) return {};
    const std::string tag = "<path class='extrusion'";
    for (std::size_t t = part.find(tag); t != std::string::npos; t = part.find(tag, t + 1)) {
      const std::size_t close = part.find('>', t), d0 = part.find(" d='", t);
      if (d0 == std::string::npos || d0 > close) continue;
      const std::size_t d1 = part.find('\'', d0 + 4);
      std::string d = part.substr(d0 + 4, d1 - (d0 + 4));
      std::replace(d.begin(), d.end(), 'M', ' ');
      std::istringstream in(d);
      for (double x, y; in >> x >> y;) {  // tenths of a pixel
        const double u = (x / 10 - p.box[0]) / p.box[2],
                     w = (p.box[1] + p.box[3] - y / 10) / p.box[3];
        p.points.emplace_back(p.frame[0] + u * (p.frame[1] - p.frame[0]),
                              p.frame[2] + w * (p.frame[3] - p.frame[2]));
      }
    }
    panels.push_back(p);
  }
  return panels;
}

// Distance from q to the nearest XY segment of `moves` [mm].
double distance_to(const std::vector<Extrusion>& moves, const Eigen::Vector2d& q) {
  double best = INFINITY;
  for (const Extrusion& m : moves) {
    const Eigen::Vector2d a = m.from.head<2>(), b = m.to.head<2>(), ab = b - a;
    const double u = std::clamp((q - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (a + u * ab - q).norm());
  }
  return best;
}

// The layers view: the panels are the layers the README names (the multiples of the smallest
// power of two that leaves at most 17 of them, layer 1 and the last), counted by the naive
// reader; each
// is labelled with its index and z, holds ticks of that z only, and draws its extrusion on that
// layer's G-code moves.
TEST(PlotLayers, OnePanelPerShownLayerWithOnlyItsZ) {
  const std::vector<Extrusion> moves = naive_extrusions(benchy, {0, 0, 0});
  const std::vector<std::vector<Extrusion>> layers = naive_layers(moves);
  const long n = static_cast<long>(layers.size());
  ASSERT_GT(n, 100);
  long stride = 1;
  while ((n - 1) / stride + 1 > 17) stride *= 2;
  std::vector<long> expected;
  for (long i = 0; i < n; i += stride) expected.push_back(i);
  if (stride > 1) expected.insert(expected.begin() + 1, 1);
  if (expected.back() != n - 1) expected.push_back(n - 1);

  const fs::path dir = scratch();
  const fs::path svg = dir / "layers.svg";
  const auto r = run(sh_quote(benchy) + " --set machine.kinematics=cartesian --format bin -o " +
                     sh_quote(dir / "ly.bin") + " --plot " + sh_quote(svg) + " --plot-view layers");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string text = read_file(svg);
  EXPECT_LT(text.size(), 2u << 20);
  const std::vector<LayerPanel> panels = layer_panels(text);
  ASSERT_EQ(panels.size(), expected.size());
  // The frame is set by every layer but the first (benchy's is a purge line across the bed).
  std::vector<Extrusion> upper;
  for (std::size_t i = 1; i < layers.size(); ++i)
    upper.insert(upper.end(), layers[i].begin(), layers[i].end());
  const std::array<double, 4> box = bounding_box(upper);
  for (std::size_t k = 0; k < panels.size(); ++k) {
    const LayerPanel& p = panels[k];
    const long i = expected[k];
    ASSERT_EQ(p.layer.size(), 1u);
    EXPECT_EQ(p.layer[0], static_cast<double>(i));
    const std::vector<Extrusion>& layer = layers[static_cast<std::size_t>(i)];
    const double z = layer.front().to.z();
    ASSERT_EQ(p.z.size(), 2u);
    EXPECT_NEAR(p.z[0], z, 1e-9) << "layer " << i;
    EXPECT_NEAR(p.z[1], z, 1e-9) << "layer " << i;
    char label[64];
    std::snprintf(label, sizeof label, "layer %ld, z = %g mm", i, z);
    EXPECT_EQ(p.label.rfind(label, 0), 0u) << p.label << " is not " << label;
    // One frame for all: the same span, holding the extrusion of the layers above the first.
    EXPECT_NEAR(p.frame[1] - p.frame[0], panels[0].frame[1] - panels[0].frame[0], 1e-9);
    EXPECT_NEAR(p.frame[3] - p.frame[2], panels[0].frame[3] - panels[0].frame[2], 1e-9);
    EXPECT_LE(p.frame[0], box[0]);
    EXPECT_GE(p.frame[1], box[1]);
    EXPECT_LE(p.frame[2], box[2]);
    EXPECT_GE(p.frame[3], box[3]);
    // What is drawn lies on this layer's moves (within the blends' deviation and a pixel), and
    // covers them: its extent is the layer's.
    ASSERT_GE(p.points.size(), 2u) << "layer " << i;
    const double px = (p.frame[1] - p.frame[0]) / p.box[2];  // [mm]
    const std::array<double, 4> lb = bounding_box(layer);
    std::array<double, 4> drawn{INFINITY, -INFINITY, INFINITY, -INFINITY};
    double worst = 0;
    for (const Eigen::Vector2d& q : p.points) {
      worst = std::max(worst, distance_to(layer, q));
      drawn[0] = std::min(drawn[0], q.x()), drawn[1] = std::max(drawn[1], q.x());
      drawn[2] = std::min(drawn[2], q.y()), drawn[3] = std::max(drawn[3], q.y());
    }
    EXPECT_LT(worst, 0.1 + px) << "layer " << i;
    for (std::size_t e = 0; e < 4; ++e) EXPECT_NEAR(drawn[e], lb[e], 0.5 + px) << "layer " << i;
  }
  ASSERT_TRUE(render(svg, dir / "layers.png", false));
  EXPECT_GT(distinct_png_rows(dir / "layers.png"), 400u);
  EXPECT_EQ(
      run(sh_quote(benchy) + " -o /dev/null --plot x.svg --plot-view layers --plot-layer 3").code,
      2);
}

// A vase-mode spiral in the layers view: one panel, whose z range is the whole spiral's.
TEST(PlotLayers, SpiralIsOnePanel) {
  const fs::path dir = scratch();
  {
    std::ofstream list(dir / "spiral_layers.xyz");
    for (int i = 0; i < 2000; ++i) {
      const double a = 2 * M_PI * i / 200.0;
      list << 30 * std::cos(a) << ' ' << 30 * std::sin(a) << ' ' << 0.2 + 0.02 * i / 200.0 << '\n';
    }
  }
  const fs::path svg = dir / "spiral_layers.svg";
  const auto r = run(sh_quote(dir / "spiral_layers.xyz") + " --format bin -o " +
                     sh_quote(dir / "sl.bin") + " --plot " + sh_quote(svg) + " --plot-view layers");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::vector<LayerPanel> panels = layer_panels(read_file(svg));
  ASSERT_EQ(panels.size(), 1u);
  ASSERT_EQ(panels[0].z.size(), 2u);
  EXPECT_NEAR(panels[0].z[0], 0.2, 1e-9);
  EXPECT_NEAR(panels[0].z[1], 0.2 + 0.02 * 1999 / 200.0, 1e-9);
}

// Long: every slicer file of the corpus, whole print on the default delta: size bound and both
// renderers.
TEST(PlotCorpus, EverySlicerFileIsBoundedAndRenders) {
  if (!std::getenv("STEADYFEED_LONG_TESTS")) GTEST_SKIP() << "set STEADYFEED_LONG_TESTS";
  const std::vector<std::pair<std::string, std::string>> files = {
      {"slicer/OctoPrint/bp_case.gcode", "-64,-59,0"},
      {"slicer/gcode-preview/benchy.gcode", "-90,-90,0"},
      {"slicer/gcode-preview/puzzle_all.gcode", "-64,-56,0"},
      {"slicer/gcode-preview/svelte-demo/benchy.gcode", "-98,-100,0"}};
  const fs::path dir = scratch();
  for (const auto& [file, shift] : files)
    for (const std::string view : {"xy", "layers"}) {
      const fs::path svg = dir / "corpus.svg";
      const auto r =
          run(sh_quote(corpus / file) + " --translate " + shift + " --format bin -o " +
              sh_quote(dir / "c.bin") + " --plot " + sh_quote(svg) + " --plot-view " + view);
      ASSERT_EQ(r.code, 0) << file << r.err;
      EXPECT_LT(fs::file_size(svg), 2u << 20) << file;
      for (bool browser : {false, true}) {
        ASSERT_TRUE(render(svg, dir / "corpus.png", browser)) << file;
        EXPECT_GT(distinct_png_rows(dir / "corpus.png"), 400u) << file;
      }
    }
}

}  // namespace
