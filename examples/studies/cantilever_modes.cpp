// Cantilever modes against beam theory: the table and figure of the
// README's "Modal analysis (`bbfem modes`)".
//
//   cantilever_modes --out DIR [--quick]
//
// The P2 cantilever of beam_modes.hpp (1 x 0.1 x 0.05 m, E = 70 GPa,
// rho = 2700 kg/m^3) with nu = 0 and nu = 0.3 on 12 x 2 x 2, 24 x 4 x 2
// and 48 x 4 x 2 cells (--quick: 12 x 2 x 2 with nu = 0 alone): the
// lowest 6 modes by modal_analysis, each bending mode identified by its
// shape (direction, and order from the nodes along the axis) and set
// against Euler-Bernoulli's and Timoshenko's frequency of that order
// (lib/fem/beam_theory.hpp). Writes DIR/cantilever_modes.csv (one row per
// bending mode), DIR/cantilever_modes.md (the README's table) and
// DIR/cantilever_modes.svg (f / f_EB of the weak-direction modes against
// their order). Exit status 1 when a bending mode of order 1..3 in the
// weak direction is not found.
#include "beam_modes.hpp"

#include <bbfem/fem/modal_analysis.hpp>
#include <bbfem/io/atomic_file.hpp>
#include <bbfem/linalg/generalized_eigen.hpp>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

namespace {

using bbfem::study::ModalBeam;

struct Row {
  double poisson = 0;
  std::array<int, 3> cells{};
  int dofs = 0, mode = 0, direction = 0, order = 0;  // direction 1 = y (strong), 2 = z (weak)
  double fe = 0, eb = 0, timoshenko = 0;          // Hz
};

/// Timoshenko's frequency (Hz) of bending order n across direction c,
/// cached: the shooting solution costs a fraction of a second for n = 3.
double timoshenko_hz(double poisson, int c, int n) {
  static std::map<std::tuple<double, int, int>, double> cache;
  const auto key = std::make_tuple(poisson, c, n);
  const auto at = cache.find(key);
  if (at != cache.end()) return at->second;
  ModalBeam beam;
  beam.poisson = poisson;
  return cache[key] = bbfem::timoshenko_omega(beam.section(c), n) / (2 * M_PI);
}

std::string cells_text(const std::array<int, 3>& c) {
  return std::to_string(c[0]) + "x" + std::to_string(c[1]) + "x" + std::to_string(c[2]);
}

/// A small line plot with linear axes (the ratios differ by percents,
/// which a log axis would flatten).
struct Series {
  std::string label, colour;
  std::vector<double> x, y;
  bool dashed = false;
};

std::string linear_svg(const std::vector<Series>& series, const std::string& title, const std::string& x_label,
                       const std::string& y_label, double x0, double x1, double y0, double y1, double y_step) {
  const double W = 640, H = 420, left = 70, right = 190, top = 40, bottom = 55;
  const double pw = W - left - right, ph = H - top - bottom;
  const auto px = [&](double v) { return left + (v - x0) / (x1 - x0) * pw; };
  const auto py = [&](double v) { return top + (y1 - v) / (y1 - y0) * ph; };
  std::ostringstream s;
  char buf[256];
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H
    << "\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  s << "<text x=\"" << left + pw / 2 << "\" y=\"22\" text-anchor=\"middle\" font-size=\"14\">" << title << "</text>\n";
  for (double y = std::ceil(y0 / y_step - 1e-9) * y_step; y <= y1 + 1e-12; y += y_step) {
    std::snprintf(buf, sizeof buf,
                  "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#ddd\"/>\n"
                  "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"end\">%.3f</text>\n",
                  left, py(y), left + pw, py(y), left - 6, py(y) + 4, y);
    s << buf;
  }
  for (int n = static_cast<int>(std::ceil(x0)); n <= x1; ++n) {
    std::snprintf(buf, sizeof buf,
                  "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#ddd\"/>\n"
                  "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\">%d</text>\n",
                  px(n), top, px(n), top + ph, px(n), top + ph + 18, n);
    s << buf;
  }
  std::snprintf(buf, sizeof buf, "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" fill=\"none\" stroke=\"black\"/>\n",
                left, top, pw, ph);
  s << buf;
  s << "<text x=\"" << left + pw / 2 << "\" y=\"" << H - 12 << "\" text-anchor=\"middle\">" << x_label << "</text>\n";
  s << "<text transform=\"translate(18," << top + ph / 2 << ") rotate(-90)\" text-anchor=\"middle\">" << y_label
    << "</text>\n";
  for (std::size_t k = 0; k < series.size(); ++k) {
    const Series& se = series[k];
    s << "<polyline fill=\"none\" stroke=\"" << se.colour << "\" stroke-width=\"1.5\""
      << (se.dashed ? " stroke-dasharray=\"6,4\"" : "") << " points=\"";
    for (std::size_t i = 0; i < se.x.size(); ++i) s << px(se.x[i]) << "," << py(se.y[i]) << " ";
    s << "\"/>\n";
    for (std::size_t i = 0; i < se.x.size(); ++i)
      s << "<circle cx=\"" << px(se.x[i]) << "\" cy=\"" << py(se.y[i]) << "\" r=\"3.5\" fill=\"" << se.colour
        << "\"/>\n";
    const double ly = top + 14 + 20 * static_cast<double>(k), lx = left + pw + 14;
    s << "<line x1=\"" << lx << "\" y1=\"" << ly - 4 << "\" x2=\"" << lx + 22 << "\" y2=\"" << ly - 4 << "\" stroke=\""
      << se.colour << "\" stroke-width=\"1.5\"" << (se.dashed ? " stroke-dasharray=\"6,4\"" : "") << "/>\n";
    s << "<text x=\"" << lx + 28 << "\" y=\"" << ly << "\">" << se.label << "</text>\n";
  }
  s << "</svg>\n";
  return s.str();
}

}  // namespace

int main(int argc, char** argv) {
  std::string out;
  bool quick = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--out") && i + 1 < argc) out = argv[++i];
    else if (!std::strcmp(argv[i], "--quick")) quick = true;
    else {
      std::cerr << "usage: cantilever_modes --out DIR [--quick]\n";
      return 1;
    }
  }
  if (out.empty()) {
    std::cerr << "usage: cantilever_modes --out DIR [--quick]\n";
    return 1;
  }
  try {
    if (!bbfem::lanczos_available()) throw std::runtime_error("needs Spectra (Debian package libspectra-dev)");
    std::vector<std::array<int, 3>> meshes = {{12, 2, 2}, {24, 4, 2}, {48, 4, 2}};
    std::vector<double> poissons = {0.0, 0.3};
    if (quick) meshes.resize(1), poissons.resize(1);
    std::vector<Row> rows;
    for (double nu : poissons)
      for (const std::array<int, 3>& cells : meshes) {
        ModalBeam beam;
        beam.poisson = nu;
        auto model = std::make_shared<const bbfem::Model>(bbfem::study::modal_beam_model(beam, cells));
        bbfem::ModalOptions o;
        o.count = 6;
        const bbfem::ModalResult r = bbfem::modal_analysis(model, o);
        std::fprintf(stderr, "nu = %.1f, %s cells: %d dofs, %.2f s\n", nu, cells_text(cells).c_str(), model->num_free(),
                     r.seconds_assembly + r.seconds_eigen);
        for (int i = 0; i < o.count; ++i)
          for (int c : {1, 2}) {
            const int n = bbfem::study::bending_order(beam, *model, r.shapes.col(i), c);
            if (!n) continue;
            Row row{nu, cells, model->num_free(), i + 1, c, n, r.frequency_hz[i], 0, 0};
            row.eb = bbfem::euler_bernoulli_omega(beam.section(c), n) / (2 * M_PI);
            row.timoshenko = timoshenko_hz(nu, c, n);
            rows.push_back(row);
          }
      }

    std::string csv = "poisson,cells,dofs,mode,direction,order,fe_hz,euler_bernoulli_hz,timoshenko_hz\n";
    char line[256];
    for (const Row& r : rows) {
      std::snprintf(line, sizeof line, "%g,%s,%d,%d,%s,%d,%.10g,%.10g,%.10g\n", r.poisson, cells_text(r.cells).c_str(),
                    r.dofs, r.mode, r.direction == 2 ? "z" : "y", r.order, r.fe, r.eb, r.timoshenko);
      csv += line;
    }
    // The table: one line per bending mode of the finest mesh, nu = 0 and 0.3.
    const std::array<int, 3> finest = meshes.back();
    std::string md = "| mode | bending | Euler-Bernoulli (Hz) | Timoshenko (Hz) | FE, nu = 0 (Hz) | vs Timoshenko |";
    if (!quick) md += " FE, nu = 0.3 (Hz) | vs Timoshenko (nu = 0.3) |";
    md += "\n|---|---|---|---|---|---|" + std::string(quick ? "" : "---|---|") + "\n";
    for (const Row& r : rows) {
      if (r.poisson != 0 || r.cells != finest) continue;
      std::snprintf(line, sizeof line, "| %d | %s%d | %.2f | %.2f | %.2f | %+.2f %% |", r.mode, r.direction == 2 ? "z" : "y",
                    r.order, r.eb, r.timoshenko, r.fe, 100 * (r.fe / r.timoshenko - 1));
      md += line;
      for (const Row& q : rows)
        if (q.poisson != 0 && q.cells == finest && q.direction == r.direction && q.order == r.order) {
          std::snprintf(line, sizeof line, " %.2f | %+.2f %% |", q.fe, 100 * (q.fe / q.timoshenko - 1));
          md += line;
        }
      md += "\n";
    }

    // The figure: weak-direction modes n = 1..3, f / f_EB (nu = 0 theory).
    const char* colours[] = {"#1f77b4", "#2ca02c", "#9467bd", "#d62728", "#ff7f0e", "#8c564b"};
    std::vector<Series> series;
    const ModalBeam beam0;
    for (double nu : poissons) {
      Series theory{nu == 0 ? "Timoshenko, nu = 0" : "Timoshenko, nu = 0.3", nu == 0 ? "black" : "#888", {}, {}, true};
      for (int n = 1; n <= 3; ++n) {
        theory.x.push_back(n);
        theory.y.push_back(timoshenko_hz(nu, 2, n) / (bbfem::euler_bernoulli_omega(beam0.section(2), n) / (2 * M_PI)));
      }
      series.push_back(theory);
    }
    int colour = 0;
    bool complete = true;
    for (double nu : poissons)
      for (const std::array<int, 3>& cells : meshes) {
        Series s{"P2 " + cells_text(cells) + ", nu = " + (nu == 0 ? std::string("0") : std::string("0.3")),
                 colours[colour++ % 6], {}, {}, false};
        for (int n = 1; n <= 3; ++n) {
          bool found = false;
          for (const Row& r : rows)
            if (r.poisson == nu && r.cells == cells && r.direction == 2 && r.order == n) {
              s.x.push_back(n);
              s.y.push_back(r.fe / r.eb);
              found = true;
            }
          complete = complete && found;
        }
        series.push_back(s);
      }
    const std::string svg = linear_svg(series, "Cantilever bending frequencies over Euler-Bernoulli's",
                                       "bending mode n (z, the weak direction)", "f / f_EB", 0.8, 3.2, 0.97, 1.015, 0.005);
    std::filesystem::create_directories(out);
    bbfem::write_file_atomically(out + "/cantilever_modes.csv", csv);
    bbfem::write_file_atomically(out + "/cantilever_modes.md", md);
    bbfem::write_file_atomically(out + "/cantilever_modes.svg", svg);
    std::cout << md;
    if (!complete) {
      std::cerr << "cantilever_modes: a weak-direction bending mode of order 1..3 was not found\n";
      return 1;
    }
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "cantilever_modes: " << e.what() << "\n";
    return 1;
  }
}
