#pragma once
// Plain-text tables of the kinetic theory, for `edmd theory` and the figure scripts.
// Whitespace-separated columns, '#' comment lines, %.10g numbers.

#include <ostream>

#include "edmd/theory.hpp"

namespace edmd::theory {

struct TableOptions {
  double e = 0.0;
  G0Model g0 = G0Model::torquato;
  TorquatoParams torquato{};
  double nu_min = 0.10, nu_max = 0.62, dnu = 0.01;
  double shear_rate = 1.0;
};

// Steady-state theory on the grid nu_min + k dnu (k = 0, 1, ...; nu_max included within 1e-9).
// Comment lines state e, the g0 model and the units, then the header
// "# nu g0 f1 f2 f3 T N S Gamma S_over_N omega0", then one row per nu.
// Throws InputError for an empty or invalid grid and for e == 1 (no steady state).
void write_table(std::ostream& out, const TableOptions& opt);

// One row per measured state point for the "theory with g0,m" curves.
void write_measured_header(std::ostream& out);
void write_measured_row(std::ostream& out, const AtMeasured& m);

}  // namespace edmd::theory
