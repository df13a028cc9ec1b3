#include "tidesph/scene/profile.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numeric>
#include <optional>
#include <sstream>

#include "tidesph/core/constants.hpp"
#include "tidesph/core/errors.hpp"

namespace tidesph::scene {

namespace {

std::vector<std::string> tokens(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> out;
  for (std::string t; in >> t;) out.push_back(t);
  return out;
}

std::optional<double> number(const std::string& token) {
  std::size_t used = 0;
  try {
    const double v = std::stod(token, &used);
    if (used == token.size()) return v;
  } catch (const std::exception&) {
  }
  return std::nullopt;
}

bool all_numbers(const std::vector<std::string>& row) {
  return !row.empty() &&
         std::all_of(row.begin(), row.end(), [](const std::string& t) { return number(t); });
}

// Linear interpolation of ys at x in the rising xs.
double interpolate(const std::vector<double>& xs, const std::vector<double>& ys, double x) {
  if (x <= xs.front()) return ys.front();
  if (x >= xs.back()) return ys.back();
  const auto hi = static_cast<std::size_t>(std::upper_bound(xs.begin(), xs.end(), x) - xs.begin());
  const std::size_t lo = hi - 1;
  const double t = (x - xs[lo]) / (xs[hi] - xs[lo]);
  return ys[lo] + t * (ys[hi] - ys[lo]);
}

}  // namespace

double StellarProfile::radius_at_mass_fraction(double f) const {
  const double target = std::clamp(f, 0.0, 1.0) * total_mass();
  const auto hi = static_cast<std::size_t>(
      std::clamp<std::ptrdiff_t>(std::upper_bound(mass.begin(), mass.end(), target) - mass.begin(),
                                 1, static_cast<std::ptrdiff_t>(mass.size()) - 1));
  const std::size_t lo = hi - 1;
  const double s = std::cbrt(target), s_lo = std::cbrt(mass[lo]), s_hi = std::cbrt(mass[hi]);
  const double t = std::clamp((s - s_lo) / (s_hi - s_lo), 0.0, 1.0);
  return radius[lo] + t * (radius[hi] - radius[lo]);
}

double StellarProfile::density_at(double r) const { return interpolate(radius, density, r); }

double StellarProfile::pressure_at(double r) const { return interpolate(radius, pressure, r); }

StellarProfile read_profile(const std::string& path, const ProfileUnits& units) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot read the profile");
  std::vector<std::vector<std::string>> lines;
  for (std::string line; std::getline(in, line);) {
    const auto row = tokens(line);
    if (!row.empty() && row.front().rfind('#', 0) != 0) lines.push_back(row);
  }
  // The table: the numeric rows at the end of the file; the line before them, if any, names the
  // columns (MESA's header block comes before that). A line of names holds no numbers: one that
  // does is a row that is not all numbers.
  std::size_t first_row = lines.size();
  while (first_row > 0 && all_numbers(lines[first_row - 1])) --first_row;
  std::vector<std::string> names;
  if (first_row > 0) {
    names = lines[first_row - 1];
    if (std::any_of(names.begin(), names.end(), [](const std::string& t) { return number(t); }))
      throw InputError(path + ": a row of the table is not numbers (the " +
                       std::to_string(first_row) + "-th line that is neither blank nor a comment)");
  }
  std::vector<std::vector<double>> rows;
  for (std::size_t k = first_row; k < lines.size(); ++k) {
    std::vector<double> row;
    for (const auto& t : lines[k]) row.push_back(*number(t));
    const std::size_t width = names.empty() ? 3 : names.size();
    if (row.size() != width)
      throw InputError(path + ": a row has " + std::to_string(row.size()) + " columns, not " +
                       std::to_string(width));
    rows.push_back(row);
  }
  if (rows.size() < 2) throw InputError(path + ": fewer than two rows of the profile");

  // Each column in code units (or empty where the file has none of its names).
  const double density_unit = units.mass_in_g / std::pow(units.length_in_cm, 3);
  const double pressure_unit =
      units.mass_in_g / (units.length_in_cm * units.time_in_s * units.time_in_s);
  std::vector<double> r, m, rho, p;
  const auto column = [&](std::vector<double>& out,
                          std::initializer_list<std::pair<const char*, double>> choices) {
    for (const auto& [name, scale] : choices) {
      const auto it = std::find(names.begin(), names.end(), std::string(name));
      if (it == names.end()) continue;
      const auto c = static_cast<std::size_t>(it - names.begin());
      const bool logarithmic = std::string(name).rfind("log", 0) == 0;
      for (const auto& row : rows)
        out.push_back((logarithmic ? std::pow(10.0, row[c]) : row[c]) * scale);
      return;
    }
  };
  if (names.empty()) {
    for (const auto& row : rows) {
      r.push_back(row[0]);
      rho.push_back(row[1]);
      p.push_back(row[2]);
    }
  } else {
    const double solar_radius = mesa_solar_radius_cm / units.length_in_cm;
    column(r, {{"radius", solar_radius},
               {"logR", solar_radius},
               {"radius_cm", 1.0 / units.length_in_cm},
               {"logR_cm", 1.0 / units.length_in_cm}});
    column(m,
           {{"mass", mesa_solar_mass_g / units.mass_in_g}, {"mass_grams", 1.0 / units.mass_in_g}});
    column(rho, {{"rho", 1.0 / density_unit}, {"logRho", 1.0 / density_unit}});
    column(p, {{"pressure", 1.0 / pressure_unit}, {"logP", 1.0 / pressure_unit}});
    if (r.empty() && m.empty())
      throw InputError(path +
                       ": no radius column (radius, logR, radius_cm) nor mass column "
                       "(mass, mass_grams)");
    if (rho.empty()) throw InputError(path + ": no density column (rho, logRho)");
    if (p.empty()) throw InputError(path + ": no pressure column (pressure, logP)");
  }
  // Centre first.
  const std::vector<double>& key = r.empty() ? m : r;
  std::vector<std::size_t> order(key.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return key[a] < key[b]; });
  const auto sorted = [&](const std::vector<double>& v) {
    std::vector<double> out;
    for (std::size_t k : order) out.push_back(v[k]);
    return out;
  };
  StellarProfile s;
  const std::vector<double> rr = r.empty() ? r : sorted(r), mm = m.empty() ? m : sorted(m);
  const std::vector<double> dd = sorted(rho), pp = sorted(p);
  for (std::size_t k = 0; k < dd.size(); ++k)
    if (!(dd[k] > 0.0) || !(pp[k] > 0.0) || !std::isfinite(dd[k]) || !std::isfinite(pp[k]))
      throw InputError(path + ": a density or pressure that is not a positive number");
  // The centre, then the rows; the missing one of r and m from dm = 4 pi r^2 rho dr with the
  // mean density of each shell.
  s.radius.push_back(0.0);
  s.mass.push_back(0.0);
  s.density.push_back(dd.front());
  s.pressure.push_back(pp.front());
  for (std::size_t k = 0; k < dd.size(); ++k) {
    const double shell_density = k == 0 ? dd[0] : 0.5 * (dd[k] + dd[k - 1]);
    double radius = 0.0, mass = 0.0;
    if (!rr.empty() && !mm.empty()) {
      radius = rr[k];
      mass = mm[k];
    } else if (!rr.empty()) {
      radius = rr[k];
      mass = s.mass.back() +
             4.0 * pi / 3.0 * (std::pow(radius, 3) - std::pow(s.radius.back(), 3)) * shell_density;
    } else {
      mass = mm[k];
      radius = std::cbrt(std::pow(s.radius.back(), 3) +
                         3.0 / (4.0 * pi) * (mass - s.mass.back()) / shell_density);
    }
    if (radius == 0.0 && mass == 0.0) {  // a row at the centre itself
      s.density.back() = dd[k];
      s.pressure.back() = pp[k];
      continue;
    }
    if (!(radius > s.radius.back()) || !(mass > s.mass.back()))
      throw InputError(path + ": radii and enclosed masses must rise together from the centre");
    s.radius.push_back(radius);
    s.mass.push_back(mass);
    s.density.push_back(dd[k]);
    s.pressure.push_back(pp[k]);
  }
  return s;
}

}  // namespace tidesph::scene
