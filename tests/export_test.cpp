// `edmd export`: every table from a real run file (made by `edmd run --observe ...`), its header
// (comment lines, then exactly one '# col ...' line naming the columns), the row widths, the
// component selection of corr, and the errors for unknown tables and missing observers. Also
// that the run file holds the new /results scalars that `edmd summary` lists.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>
#include <sstream>
#include <string>
#include <vector>

#include "edmd/error.hpp"
#include "edmd/export.hpp"
#include "edmd/h5md_reader.hpp"
#include "scratch_dir.hpp"

namespace edmd {
namespace {

struct Table {
  std::vector<std::string> comments;
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
};

std::vector<std::string> words(const std::string& s) {
  std::istringstream in(s);
  std::vector<std::string> w;
  for (std::string x; in >> x;) w.push_back(x);
  return w;
}

Table parse(const std::string& text) {
  Table t;
  std::istringstream in(text);
  bool data = false;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind('#', 0) == 0) {
      EXPECT_FALSE(data) << "comment after the data: " << line;
      t.comments.push_back(line);
      continue;
    }
    data = true;
    std::vector<double> r;
    for (const auto& w : words(line)) r.push_back(std::strtod(w.c_str(), nullptr));
    t.rows.push_back(r);
  }
  if (!t.comments.empty()) {
    auto w = words(t.comments.back().substr(1));
    t.columns = w;
  }
  return t;
}

class Export : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scratch_ = new edmd::test::ScratchDir("edmd_export_test");
    full_ = (scratch_->path() / "full.h5").string();
    bare_ = (scratch_->path() / "bare.h5").string();
    const std::string common =
        fmt::format("{} run --nu 0.3 --e 0.9 --box 10,10,12 --relax 2 --collisions-per-particle 60 --batches 10 --quiet",
                    EDMD_BINARY);
    ASSERT_EQ(std::system((common + " --observe tcoll,cn,rdf,corr,profile --out " + full_).c_str()), 0);
    ASSERT_EQ(std::system((common + " --out " + bare_).c_str()), 0);
  }
  static void TearDownTestSuite() {
    delete scratch_;
    scratch_ = nullptr;
  }
  static Table table(const std::string& file, const std::string& what, const ExportOptions& o = {}) {
    std::ostringstream out;
    export_table(file, what, o, out);
    return parse(out.str());
  }
  static edmd::test::ScratchDir* scratch_;
  static std::string full_, bare_;
};
test::ScratchDir* Export::scratch_ = nullptr;
std::string Export::full_, Export::bare_;

void expect_shape(const Table& t, const std::vector<std::string>& cols, std::size_t min_rows,
                  const std::string& file = "full.h5") {
  EXPECT_EQ(t.columns, cols);
  EXPECT_GE(t.rows.size(), min_rows);
  for (const auto& r : t.rows) ASSERT_EQ(r.size(), cols.size());
  ASSERT_GE(t.comments.size(), 3u);
  EXPECT_NE(t.comments[0].find(file), std::string::npos) << t.comments[0];
  bool params = false;
  for (const auto& c : t.comments) params = params || (c.find("e = 0.9") != std::string::npos && c.find("N = ") != std::string::npos);
  EXPECT_TRUE(params);
}

TEST_F(Export, CnTablesAreNormalisedDensitiesWithTemperaturesInTheHeader) {
  for (const std::string what : {"cn_all", "cn_interval"}) {
    const Table t = table(full_, what);
    expect_shape(t, {"cn_lo", "cn_hi", "cn", "P", "P_err"}, 100);
    double s = 0.0;
    for (const auto& r : t.rows) {
      EXPECT_NEAR(r[2], 0.5 * (r[0] + r[1]), 1e-9 * (1.0 + r[2]));
      s += r[3] * (r[1] - r[0]);
    }
    EXPECT_NEAR(s, 1.0, 1e-6) << what;
    bool T = false, Tc = false;
    for (const auto& c : t.comments) {
      T = T || c.rfind("# T = ", 0) == 0;
      Tc = Tc || c.rfind("# T_coll = ", 0) == 0;
    }
    EXPECT_TRUE(T && Tc) << what;
  }
}

TEST_F(Export, RdfProfileAndTimeSeries) {
  expect_shape(table(full_, "rdf"), {"r_lo", "r_hi", "r", "g", "g_err"}, 400);
  const Table p = table(full_, "profile");
  expect_shape(p, {"z", "nu", "nu_err", "ux", "ux_err", "ux_minus_shear", "ux_minus_shear_err", "T", "T_err"}, 20);
  EXPECT_EQ(p.rows.size(), 20u);
  for (const auto& r : p.rows) EXPECT_NEAR(r[1], 0.3, 0.1);
  expect_shape(table(full_, "temperature"), {"time", "strain", "T"}, 100);
  const std::vector<std::string> bc{"time", "strain", "T", "pressure_xx", "pressure_yy", "pressure_zz", "pressure_xy",
                                    "pressure_xz", "pressure_yz", "dissipation_rate", "collision_frequency"};
  const Table b = table(full_, "blocks");
  expect_shape(b, bc, 10);
  EXPECT_EQ(b.rows.size(), 10u);
  for (const auto& r : b.rows) EXPECT_LT(r[7], 0.0);  // Sigma_xz < 0 under shear
  expect_shape(table(full_, "relaxation"), bc, 100);
  expect_shape(table(bare_, "blocks"), bc, 10, "bare.h5");  // without observers too
}

TEST_F(Export, CorrAllComponentsOrASelection) {
  const Table all = table(full_, "corr");
  ASSERT_EQ(all.columns.size(), 1u + 2u * 27u);
  EXPECT_EQ(all.columns[1], "C_x_xx");
  EXPECT_EQ(all.columns[2], "C_x_xx_err");
  EXPECT_EQ(all.columns.back(), "C_z_zz_err");
  ExportOptions o;
  o.components = {"x:xx", "z:zz", "y:xy"};
  const Table sel = table(full_, "corr", o);
  expect_shape(sel, {"R", "C_x_xx", "C_x_xx_err", "C_z_zz", "C_z_zz_err", "C_y_xy", "C_y_xy_err"}, 10);
  // The same numbers as in the full table, and R on the 0.1 grid.
  for (std::size_t k = 0; k < sel.rows.size() && k < all.rows.size(); ++k) {
    EXPECT_DOUBLE_EQ(sel.rows[k][0], all.rows[k][0]);
    EXPECT_NEAR(sel.rows[k][0] * 10.0, std::round(sel.rows[k][0] * 10.0), 1e-9);
  }
  o.components = {"x:xq"};
  EXPECT_THROW(table(full_, "corr", o), InputError);
}

TEST_F(Export, ErrorsNameTheObserverToEnable) {
  for (const auto& [what, obs] : std::vector<std::pair<std::string, std::string>>{
           {"cn_all", "cn"}, {"cn_interval", "cn"}, {"rdf", "rdf"}, {"corr", "corr"}, {"profile", "profile"}}) {
    try {
      table(bare_, what);
      ADD_FAILURE() << what << " did not throw";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("run with --observe " + obs), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(table(full_, "nonsense"), InputError);
  ExportOptions o;
  o.components = {"x:xx"};
  EXPECT_THROW(table(full_, "rdf", o), InputError);
  EXPECT_THROW(table((scratch_->path() / "missing.h5").string(), "rdf"), IoError);
  EXPECT_EQ(export_catalogue().size(), 8u);
}

TEST_F(Export, RunFileHoldsTheNewScalars) {
  io::H5Reader r(full_);
  for (const std::string n : {"collisional_temperature", "g0_measured", "g0_measured_coll", "rdf_contact_peak",
                              "uniformity_nu", "uniformity_ux", "uniform", "dissipation_rate_tcoll",
                              "cn_interval_temperature"}) {
    ASSERT_TRUE(r.exists("/results/" + n)) << n;
    for (const std::string a : {"error", "batches", "batch_autocorrelation", "unit", "description"})
      EXPECT_TRUE(r.has_attr("/results/" + n, a)) << n << " " << a;
  }
  EXPECT_EQ(r.attr_int("/results/collisional_temperature", "batches"), 10);
  EXPECT_TRUE(r.has_attr("/results/uniform", "max_deviation"));
  for (const std::string g : {"tcoll", "cn", "rdf", "corr", "profile"}) EXPECT_TRUE(r.exists("/observables/" + g)) << g;
  io::H5Reader b(bare_);
  EXPECT_FALSE(b.exists("/results/collisional_temperature"));
}

}  // namespace
}  // namespace edmd
