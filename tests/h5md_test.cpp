// H5Writer / H5Reader: exact round trips, atomic commit, and clean IoErrors for bad files.
// Foreign files (float32 data, fixed-length strings, other creators) are built with the HDF5
// C API directly, so the tests depend neither on h5dump nor on h5py.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <sys/stat.h>
#include <unistd.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "edmd/error.hpp"
#include "edmd/h5md_reader.hpp"
#include "edmd/h5md_writer.hpp"
#include "scratch_dir.hpp"

namespace fs = std::filesystem;
using edmd::IoError;
using edmd::io::Attr;
using edmd::io::H5Reader;
using edmd::io::H5Writer;

namespace {

// One fresh directory per test, so that a leftover from one test cannot make another pass.
class TempDirTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    scratch_ = std::make_unique<edmd::test::ScratchDir>(std::string("edmd_h5md_") + info->test_suite_name() + "_" +
                                                  info->name());
    dir_ = scratch_->path();
  }
  void TearDown() override { scratch_.reset(); }
  std::unique_ptr<edmd::test::ScratchDir> scratch_;
  fs::path dir_;

  std::vector<fs::path> entries() const {
    std::vector<fs::path> out;
    for (const auto& e : fs::directory_iterator(dir_)) out.push_back(e.path().filename());
    std::sort(out.begin(), out.end());
    return out;
  }
};

// The message must be one line and name the file: that is all a user sees from the CLI.
void expect_io_error(const std::function<void()>& f, const fs::path& file, const std::string& fragment) {
  try {
    f();
    ADD_FAILURE() << "expected IoError mentioning '" << fragment << "'";
  } catch (const IoError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(file.string()), std::string::npos) << msg;
    EXPECT_NE(msg.find(fragment), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected IoError, got another exception: " << e.what();
  }
}

void write_minimal_run(const fs::path& p, double value = 1.0) {
  H5Writer w(p);
  w.write_h5md_header("test-1.0");
  w.write_scalar("/parameters/value", value);
  w.write("/particles/all/position", std::vector<double>(300, 0.5), {100, 3});
  w.commit();
}

void write_bytes(const fs::path& p, const std::string& bytes) {
  std::ofstream out(p, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

std::string read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// Bitwise, so that NaN payloads and -0.0 count too.
void expect_bits_equal(const std::vector<double>& a, const std::vector<double>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i)
    EXPECT_EQ(std::bit_cast<std::uint64_t>(a[i]), std::bit_cast<std::uint64_t>(b[i])) << "index " << i;
}

// --- raw HDF5 helpers for foreign files -----------------------------------------------------

struct RawFile {
  explicit RawFile(const fs::path& p, bool create = true) {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    id = create ? H5Fcreate(p.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT)
                : H5Fopen(p.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    if (id < 0) throw std::runtime_error("cannot create or open " + p.string());
  }
  RawFile(const RawFile&) = delete;
  RawFile& operator=(const RawFile&) = delete;
  ~RawFile() { H5Fclose(id); }
  hid_t group(const char* path) {
    hid_t g = H5Gcreate2(id, path, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Gclose(g);
    return g;
  }
  void fixed_string_attr(const char* obj, const char* name, const std::string& value, H5T_str_t pad = H5T_STR_NULLTERM) {
    hid_t o = H5Oopen(id, obj, H5P_DEFAULT);
    hid_t t = H5Tcopy(H5T_C_S1);
    H5Tset_size(t, value.size() + (pad == H5T_STR_NULLTERM ? 1 : 0));
    H5Tset_strpad(t, pad);
    hid_t s = H5Screate(H5S_SCALAR);
    hid_t a = H5Acreate2(o, name, t, s, H5P_DEFAULT, H5P_DEFAULT);
    std::string buf = value;
    buf.resize(H5Tget_size(t), '\0');
    H5Awrite(a, t, buf.data());
    H5Aclose(a);
    H5Sclose(s);
    H5Tclose(t);
    H5Oclose(o);
  }
  void fixed_string_dataset(const char* path, const std::string& value, std::size_t size, H5T_str_t pad) {
    hid_t t = H5Tcopy(H5T_C_S1);
    H5Tset_size(t, size);
    H5Tset_strpad(t, pad);
    hid_t s = H5Screate(H5S_SCALAR);
    hid_t d = H5Dcreate2(id, path, t, s, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    std::string buf = value;
    buf.resize(size, pad == H5T_STR_SPACEPAD ? ' ' : '\0');
    H5Dwrite(d, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data());
    H5Dclose(d);
    H5Sclose(s);
    H5Tclose(t);
  }
  template <class T>
  void dataset(const char* path, hid_t file_type, hid_t mem_type, const std::vector<T>& data,
               const std::vector<hsize_t>& dims) {
    hid_t s = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
    hid_t d = H5Dcreate2(id, path, file_type, s, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Dwrite(d, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data());
    H5Dclose(d);
    H5Sclose(s);
  }
  hid_t id;
};

// An H5MD header as h5py would write it: fixed-length creator strings, int32 version.
void write_foreign_h5md(const fs::path& p, const std::string& creator) {
  RawFile f(p);
  f.group("/h5md");
  f.group("/h5md/creator");
  f.group("/h5md/author");
  f.fixed_string_attr("/h5md/creator", "name", creator);
  f.fixed_string_attr("/h5md/creator", "version", "9.9");
  f.fixed_string_attr("/h5md/author", "name", "someone");
}

// --- round trips ------------------------------------------------------------------------------

class H5mdRoundTrip : public TempDirTest {};

TEST_F(H5mdRoundTrip, HeaderIsH5md11WithEdmdCreator) {
  const auto p = dir_ / "run.h5";
  {
    H5Writer w(p);
    w.write_h5md_header("1.2.3-g abc", "Jane Doe");
    w.commit();
  }
  H5Reader r(p);
  EXPECT_EQ(r.attr_ints("/h5md", "version"), (std::vector<std::int64_t>{1, 1}));
  EXPECT_EQ(r.attr_doubles("/h5md", "version"), (std::vector<double>{1.0, 1.0}));
  EXPECT_EQ(r.attr_string("/h5md/author", "name"), "Jane Doe");
  EXPECT_EQ(r.attr_string("/h5md/creator", "name"), "edmd");
  EXPECT_EQ(r.attr_string("/h5md/creator", "version"), "1.2.3-g abc");
  EXPECT_EQ(r.list("/h5md"), (std::vector<std::string>{"author", "creator"}));
}

TEST_F(H5mdRoundTrip, DefaultAuthorIsEdmd) {
  const auto p = dir_ / "run.h5";
  {
    H5Writer w(p);
    w.write_h5md_header("v");
    w.commit();
  }
  EXPECT_EQ(H5Reader(p).attr_string("/h5md/author", "name"), "edmd");
}

TEST_F(H5mdRoundTrip, ScalarsDoublesIntsStrings) {
  const auto p = dir_ / "run.h5";
  const std::vector<double> d1{0.1, -2.5, 1e-300, 6.02214076e23, std::numeric_limits<double>::denorm_min(), -0.0,
                               std::numeric_limits<double>::infinity(), std::numeric_limits<double>::quiet_NaN()};
  std::vector<double> d2(std::size_t{4} * 3);
  for (std::size_t i = 0; i < d2.size(); ++i) d2[i] = std::sqrt(static_cast<double>(i) + 0.5);
  const std::vector<std::int64_t> i1{0, -1, std::numeric_limits<std::int64_t>::min(),
                                     std::numeric_limits<std::int64_t>::max(), 42};
  const std::vector<std::int64_t> i2{1, 2, 3, 4, 5, 6};
  const std::string utf8 = "φ = 0.5, ε ∈ (0,1] — ünïcødé";
  {
    H5Writer w(p);
    w.write_h5md_header("v");
    w.write_scalar("/parameters/phi", 0.1 + 0.2);
    w.write_scalar("nested/relative/scalar", -1.0 / 3.0);
    w.write("/data/d1", d1, {d1.size()});
    w.write("/data/d2", d2, {4, 3});
    w.write("/data/i1", i1, {i1.size()});
    w.write("/data/i2", i2, {2, 3});
    w.write("/data/d3", std::vector<double>(24, 7.0), {2, 3, 4});
    w.write("/data/dscalar", std::vector<double>{2.0}, {});
    w.write_string("/parameters/name", utf8);
    w.write_string("/parameters/empty", "");
    w.commit();
  }
  H5Reader r(p);
  EXPECT_EQ(r.read_scalar("/parameters/phi"), 0.1 + 0.2);
  EXPECT_EQ(r.read_scalar("/nested/relative/scalar"), -1.0 / 3.0);
  std::vector<std::size_t> dims;
  expect_bits_equal(r.read_doubles("/data/d1", &dims), d1);
  EXPECT_EQ(dims, (std::vector<std::size_t>{d1.size()}));
  expect_bits_equal(r.read_doubles("/data/d2", &dims), d2);
  EXPECT_EQ(dims, (std::vector<std::size_t>{4, 3}));
  EXPECT_EQ(r.read_ints("/data/i1", &dims), i1);
  EXPECT_EQ(dims, (std::vector<std::size_t>{i1.size()}));
  EXPECT_EQ(r.read_ints("/data/i2", &dims), i2);
  EXPECT_EQ(dims, (std::vector<std::size_t>{2, 3}));
  EXPECT_EQ(r.read_doubles("/data/d3", &dims), std::vector<double>(24, 7.0));
  EXPECT_EQ(dims, (std::vector<std::size_t>{2, 3, 4}));
  EXPECT_EQ(r.read_doubles("/data/dscalar", &dims), std::vector<double>{2.0});
  EXPECT_TRUE(dims.empty());
  EXPECT_EQ(r.read_scalar("/data/dscalar"), 2.0);
  EXPECT_EQ(r.read_string("/parameters/name"), utf8);
  EXPECT_EQ(r.read_string("/parameters/empty"), "");
  // Small integers are exact as doubles, so reading ints as doubles is allowed.
  EXPECT_EQ(r.read_doubles("/data/i2"), (std::vector<double>{1, 2, 3, 4, 5, 6}));
}

TEST_F(H5mdRoundTrip, EmptyDatasets) {
  const auto p = dir_ / "run.h5";
  {
    H5Writer w(p);
    w.write_h5md_header("v");
    w.write("/e/d", std::vector<double>{}, {0});
    w.write("/e/d2", std::vector<double>{}, {0, 3});
    w.write("/e/i", std::vector<std::int64_t>{}, {0});
    w.write_time_series("/observables/none", {}, {}, {});
    w.set_attr("/e/d", "empty", std::vector<double>{});
    w.commit();
  }
  H5Reader r(p);
  std::vector<std::size_t> dims;
  EXPECT_TRUE(r.read_doubles("/e/d", &dims).empty());
  EXPECT_EQ(dims, (std::vector<std::size_t>{0}));
  EXPECT_TRUE(r.read_doubles("/e/d2", &dims).empty());
  EXPECT_EQ(dims, (std::vector<std::size_t>{0, 3}));
  EXPECT_TRUE(r.read_ints("/e/i").empty());
  EXPECT_TRUE(r.read_ints("/observables/none/step").empty());
  EXPECT_TRUE(r.attr_doubles("/e/d", "empty").empty());
}

TEST_F(H5mdRoundTrip, EveryAttrAlternativeOnGroupsAndDatasets) {
  const auto p = dir_ / "run.h5";
  const std::vector<std::pair<std::string, Attr>> attrs{
      {"d", Attr{0.7071067811865476}},
      {"i", Attr{std::int64_t{-1234567890123}}},
      {"s", Attr{std::string("Lees–Edwards")}},
      {"vd", Attr{std::vector<double>{1.5, -0.0, 1e308}}},
      {"vi", Attr{std::vector<std::int64_t>{std::numeric_limits<std::int64_t>::min(), 0, 7}}},
  };
  {
    H5Writer w(p);
    w.write_h5md_header("v");
    w.create_group("/parameters");
    w.write("/particles/all/box/edges", std::vector<double>{10, 10, 10}, {3});
    for (const auto* obj : {"/parameters", "/particles/all/box/edges", "/"})
      for (const auto& [name, value] : attrs) w.set_attr(obj, name, value);
    w.set_attr("/parameters", "replaced", Attr{1.0});
    w.set_attr("/parameters", "replaced", Attr{std::string("now a string")});
    w.commit();
  }
  H5Reader r(p);
  for (const auto* obj : {"/parameters", "/particles/all/box/edges", "/"}) {
    SCOPED_TRACE(obj);
    EXPECT_EQ(r.attr_double(obj, "d"), 0.7071067811865476);
    EXPECT_EQ(r.attr_int(obj, "i"), -1234567890123);
    EXPECT_EQ(r.attr_string(obj, "s"), "Lees–Edwards");
    expect_bits_equal(r.attr_doubles(obj, "vd"), {1.5, -0.0, 1e308});
    EXPECT_EQ(r.attr_ints(obj, "vi"),
              (std::vector<std::int64_t>{std::numeric_limits<std::int64_t>::min(), 0, 7}));
    EXPECT_TRUE(r.has_attr(obj, "vi"));
    EXPECT_FALSE(r.has_attr(obj, "nope"));
    // A scalar reads as a one-element array, and a small int exactly as a double.
    EXPECT_EQ(r.attr_doubles(obj, "d"), std::vector<double>{0.7071067811865476});
    EXPECT_EQ(r.attr_double(obj, "i"), -1234567890123.0);
  }
  EXPECT_EQ(r.attr_string("/parameters", "replaced"), "now a string");
}

TEST_F(H5mdRoundTrip, TimeSeries) {
  const auto p = dir_ / "run.h5";
  const std::vector<std::int64_t> step{0, 10, 20, 30};
  const std::vector<double> time{0.0, 0.125, 0.25, 0.375};
  const std::vector<double> temp{1.0, 0.9, 0.81, 0.729};
  std::vector<double> stress(std::size_t{4} * 6);
  for (std::size_t i = 0; i < stress.size(); ++i) stress[i] = 0.01 * static_cast<double>(i);
  {
    H5Writer w(p);
    w.write_h5md_header("v");
    w.write_time_series("/observables/temperature", step, time, temp);
    w.write_time_series("/observables/stress/", step, time, stress, 6);
    w.commit();
  }
  H5Reader r(p);
  EXPECT_EQ(r.list("/observables"), (std::vector<std::string>{"stress", "temperature"}));
  EXPECT_EQ(r.list("/observables/temperature"), (std::vector<std::string>{"step", "time", "value"}));
  std::vector<std::size_t> dims;
  EXPECT_EQ(r.read_ints("/observables/temperature/step", &dims), step);
  EXPECT_EQ(dims, (std::vector<std::size_t>{4}));
  EXPECT_EQ(r.read_doubles("/observables/temperature/time"), time);
  EXPECT_EQ(r.read_doubles("/observables/temperature/value", &dims), temp);
  EXPECT_EQ(dims, (std::vector<std::size_t>{4}));
  EXPECT_EQ(r.read_doubles("/observables/stress/value", &dims), stress);
  EXPECT_EQ(dims, (std::vector<std::size_t>{4, 6}));
}

TEST_F(H5mdRoundTrip, LargeCompressedDatasetIsExact) {
  const auto p = dir_ / "run.h5";
  const std::size_t n = 200'000;
  std::vector<double> x(n * 3);
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (auto& v : x) v = u(rng);
  std::vector<std::int64_t> ids(n);
  for (std::size_t i = 0; i < n; ++i) ids[i] = static_cast<std::int64_t>(i * 7919);
  {
    H5Writer w(p);
    w.write_h5md_header("v");
    w.write("/particles/all/position/value", x, {n, 3});
    w.write("/particles/all/id", ids, {n});
    w.commit();
  }
  H5Reader r(p);
  std::vector<std::size_t> dims;
  expect_bits_equal(r.read_doubles("/particles/all/position/value", &dims), x);
  EXPECT_EQ(dims, (std::vector<std::size_t>{n, 3}));
  EXPECT_EQ(r.read_ints("/particles/all/id"), ids);
  // Constant-stride ids compress well; random doubles do not. Either way the file is finite.
  EXPECT_LT(fs::file_size(p), (x.size() + ids.size()) * 8 + 100'000);
}

TEST_F(H5mdRoundTrip, ExistsAndList) {
  const auto p = dir_ / "run.h5";
  {
    H5Writer w(p);
    w.write_h5md_header("v");
    w.create_group("/a/b/c");
    w.create_group("/a/b");  // existing groups are fine
    w.create_group("/");
    w.write_scalar("/a/z", 1.0);
    w.write_scalar("/a/m", 2.0);
    w.commit();
  }
  H5Reader r(p);
  EXPECT_TRUE(r.exists("/"));
  EXPECT_TRUE(r.exists("/a/b/c"));
  EXPECT_TRUE(r.exists("/a/z"));
  EXPECT_TRUE(r.exists("a/z"));
  EXPECT_FALSE(r.exists("/a/y"));
  EXPECT_FALSE(r.exists("/nope/deeper/still"));
  EXPECT_FALSE(r.exists(""));
  EXPECT_EQ(r.list("/a"), (std::vector<std::string>{"b", "m", "z"}));
  EXPECT_EQ(r.list("/"), (std::vector<std::string>{"a", "h5md"}));
  EXPECT_TRUE(r.list("/a/b/c").empty());
}

// Files written by other tools (h5py, older versions): float32, fixed strings, int32/uint8.
TEST_F(H5mdRoundTrip, ReadsForeignTypes) {
  const auto p = dir_ / "foreign.h5";
  const std::vector<float> f32{0.5f, -1.25f, std::numeric_limits<float>::infinity(), 3.0e38f};
  const std::vector<std::int64_t> huge{(std::int64_t{1} << 53) + 1};
  write_foreign_h5md(p, "edmd");
  {
    RawFile f(p, false);
    f.dataset("/f32", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, f32, {2, 2});
    f.dataset("/f32be", H5T_IEEE_F32BE, H5T_NATIVE_FLOAT, f32, {4});
    f.dataset("/f64be", H5T_IEEE_F64BE, H5T_NATIVE_DOUBLE, std::vector<double>{1.0 / 3.0, -7.0}, {2});
    f.dataset("/i32", H5T_STD_I32BE, H5T_NATIVE_INT32, std::vector<std::int32_t>{-5, 0, 2147483647}, {3});
    f.dataset("/u8", H5T_STD_U8LE, H5T_NATIVE_UINT8, std::vector<std::uint8_t>{0, 255}, {2});
    f.dataset("/u64big", H5T_STD_U64LE, H5T_NATIVE_UINT64,
              std::vector<std::uint64_t>{1, std::numeric_limits<std::uint64_t>::max()}, {2});
    f.dataset("/huge", H5T_STD_I64LE, H5T_NATIVE_INT64, huge, {1});
    f.fixed_string_dataset("/s_nullterm", "hello", 8, H5T_STR_NULLTERM);
    f.fixed_string_dataset("/s_nullpad", "abc", 3, H5T_STR_NULLPAD);
    f.fixed_string_dataset("/s_spacepad", "xy", 6, H5T_STR_SPACEPAD);
  }
  H5Reader r(p);
  EXPECT_EQ(r.attr_string("/h5md/creator", "version"), "9.9");
  std::vector<std::size_t> dims;
  const auto f = r.read_doubles("/f32", &dims);
  EXPECT_EQ(dims, (std::vector<std::size_t>{2, 2}));
  EXPECT_EQ(f, (std::vector<double>{0.5, -1.25, std::numeric_limits<double>::infinity(), double(3.0e38f)}));
  EXPECT_EQ(r.read_doubles("/f32be"), f);
  EXPECT_EQ(r.read_doubles("/f64be"), (std::vector<double>{1.0 / 3.0, -7.0}));
  EXPECT_EQ(r.read_ints("/i32"), (std::vector<std::int64_t>{-5, 0, 2147483647}));
  EXPECT_EQ(r.read_doubles("/i32"), (std::vector<double>{-5, 0, 2147483647}));
  EXPECT_EQ(r.read_ints("/u8"), (std::vector<std::int64_t>{0, 255}));
  EXPECT_EQ(r.read_string("/s_nullterm"), "hello");
  EXPECT_EQ(r.read_string("/s_nullpad"), "abc");
  EXPECT_EQ(r.read_string("/s_spacepad"), "xy");
  // Silent clamping or rounding would corrupt step counters: these must be errors.
  expect_io_error([&] { r.read_ints("/u64big"); }, p, "/u64big: value 18446744073709551615 does not fit in int64");
  expect_io_error([&] { r.read_doubles("/huge"); }, p, "not exactly representable as double");
  EXPECT_EQ(r.read_ints("/huge"), huge);
  expect_io_error([&] { r.read_ints("/f32"); }, p, "/f32: stored as float, not an integer");
}

// --- atomic commit --------------------------------------------------------------------------

class H5mdAtomicity : public TempDirTest {};

TEST_F(H5mdAtomicity, TempFileOnlyUntilCommit) {
  const auto p = dir_ / "run.h5";
  H5Writer w(p);
  EXPECT_EQ(w.final_path(), p);
  EXPECT_EQ(w.temp_path(), fs::path(p.string() + ".tmp." + std::to_string(::getpid())));
  w.write_h5md_header("v");
  w.write_scalar("/x", 1.0);
  EXPECT_FALSE(fs::exists(p));
  EXPECT_TRUE(fs::exists(w.temp_path()));
  w.commit();
  EXPECT_TRUE(fs::exists(p));
  EXPECT_FALSE(fs::exists(w.temp_path()));
  EXPECT_EQ(entries(), std::vector<fs::path>{"run.h5"});
  EXPECT_EQ(H5Reader(p).read_scalar("/x"), 1.0);
}

TEST_F(H5mdAtomicity, UncommittedWriterLeavesNothing) {
  const auto p = dir_ / "run.h5";
  fs::path temp;
  {
    H5Writer w(p);
    temp = w.temp_path();
    w.write_h5md_header("v");
    w.write("/big", std::vector<double>(100'000, 1.0), {100'000});
    EXPECT_TRUE(fs::exists(temp));
  }
  EXPECT_FALSE(fs::exists(temp));
  EXPECT_FALSE(fs::exists(p));
  EXPECT_TRUE(entries().empty());
}

TEST_F(H5mdAtomicity, ExceptionDuringWritingLeavesNothing) {
  const auto p = dir_ / "run.h5";
  auto run = [&] {
    H5Writer w(p);
    w.write_h5md_header("v");
    w.write_scalar("/x", 1.0);
    throw std::runtime_error("simulated failure mid-run");
  };
  EXPECT_THROW(run(), std::runtime_error);
  EXPECT_TRUE(entries().empty());
  // An IoError from the writer itself unwinds the same way.
  auto bad = [&] {
    H5Writer w(p);
    w.write_scalar("/x", 1.0);
    w.write_scalar("/x", 2.0);
    w.commit();
  };
  expect_io_error(bad, p, "/x: already exists");
  EXPECT_TRUE(entries().empty());
}

TEST_F(H5mdAtomicity, CommitReplacesExistingFileAtomically) {
  const auto p = dir_ / "run.h5";
  write_minimal_run(p, 1.0);
  struct stat before {};
  ASSERT_EQ(::stat(p.c_str(), &before), 0);
  H5Reader old_reader(p);  // keeps the old inode open across the replacement

  H5Writer w(p);
  w.write_h5md_header("v");
  w.write_scalar("/parameters/value", 2.0);
  // Until commit, anyone opening the final name still sees the complete old run.
  EXPECT_EQ(H5Reader(p).read_scalar("/parameters/value"), 1.0);
  w.commit();

  struct stat after {};
  ASSERT_EQ(::stat(p.c_str(), &after), 0);
  EXPECT_NE(before.st_ino, after.st_ino) << "replaced by rename, not rewritten in place";
  EXPECT_EQ(H5Reader(p).read_scalar("/parameters/value"), 2.0);
  EXPECT_EQ(old_reader.read_scalar("/parameters/value"), 1.0);
  EXPECT_EQ(entries(), std::vector<fs::path>{"run.h5"});
}

TEST_F(H5mdAtomicity, FailedReplacementKeepsOldFile) {
  const auto p = dir_ / "run.h5";
  write_minimal_run(p, 1.0);
  {
    H5Writer w(p);
    w.write_scalar("/parameters/value", 2.0);
  }
  EXPECT_EQ(H5Reader(p).read_scalar("/parameters/value"), 1.0);
  EXPECT_EQ(entries(), std::vector<fs::path>{"run.h5"});
}

TEST_F(H5mdAtomicity, NoWritesAfterCommit) {
  const auto p = dir_ / "run.h5";
  H5Writer w(p);
  w.write_h5md_header("v");
  w.commit();
  expect_io_error([&] { w.write_scalar("/y", 1.0); }, p, "already committed");
  expect_io_error([&] { w.set_attr("/h5md", "x", Attr{1.0}); }, p, "already committed");
  expect_io_error([&] { w.commit(); }, p, "already committed");
  EXPECT_TRUE(fs::exists(p));  // a second commit must not delete the committed file
  EXPECT_EQ(entries(), std::vector<fs::path>{"run.h5"});
}

TEST_F(H5mdAtomicity, RelativePathInCurrentDirectory) {
  const auto cwd = fs::current_path();
  fs::current_path(dir_);
  {
    H5Writer w("rel.h5");
    w.write_h5md_header("v");
    EXPECT_TRUE(fs::exists(w.temp_path()));
    w.commit();
  }
  fs::current_path(cwd);
  EXPECT_EQ(entries(), std::vector<fs::path>{"rel.h5"});
}

// --- writer errors --------------------------------------------------------------------------

class H5mdWriterErrors : public TempDirTest {};

TEST_F(H5mdWriterErrors, MissingDirectory) {
  const auto p = dir_ / "no" / "such" / "dir" / "run.h5";
  expect_io_error([&] { H5Writer w(p); }, p, "does not exist");
  EXPECT_TRUE(entries().empty());
}

TEST_F(H5mdWriterErrors, ParentIsARegularFile) {
  write_bytes(dir_ / "plain", "x");
  const auto p = dir_ / "plain" / "run.h5";
  expect_io_error([&] { H5Writer w(p); }, p, "does not exist");
  EXPECT_EQ(entries(), std::vector<fs::path>{"plain"});
}

TEST_F(H5mdWriterErrors, FinalPathIsADirectory) {
  fs::create_directory(dir_ / "run.h5");
  const auto p = dir_ / "run.h5";
  expect_io_error([&] { H5Writer w(p); }, p, "is a directory");
  EXPECT_EQ(entries(), std::vector<fs::path>{"run.h5"});
}

TEST_F(H5mdWriterErrors, UnwritableDirectory) {
  const auto ro = dir_ / "ro";
  fs::create_directory(ro);
  fs::permissions(ro, fs::perms::owner_read | fs::perms::owner_exec);
  if (::access(ro.c_str(), W_OK) == 0) GTEST_SKIP() << "running with permission override (root): cannot test";
  const auto p = ro / "run.h5";
  expect_io_error([&] { H5Writer w(p); }, p, "Permission denied");
  fs::permissions(ro, fs::perms::owner_all);
  EXPECT_TRUE(fs::is_empty(ro));
}

// /proc refuses new files even for root, so this covers the unwritable case everywhere.
TEST_F(H5mdWriterErrors, UnwritableSystemDirectory) {
  if (!fs::is_directory("/proc/self")) GTEST_SKIP() << "no /proc";
  const fs::path p = "/proc/self/edmd_run.h5";
  expect_io_error([&] { H5Writer w(p); }, p, "cannot create");
  EXPECT_FALSE(fs::exists(p));
}

TEST_F(H5mdWriterErrors, BadArgumentsNameTheObject) {
  const auto p = dir_ / "run.h5";
  H5Writer w(p);
  expect_io_error([&] { w.write("/d", std::vector<double>{1, 2, 3}, {2, 2}); }, p, "/d: 3 values do not match dims [2, 2]");
  w.write("/i", std::vector<std::int64_t>{1}, {});  // dims {} is a scalar
  w.write_scalar("/s", 1.0);
  expect_io_error([&] { w.write_scalar("/s", 2.0); }, p, "/s: already exists");
  expect_io_error([&] { w.create_group("/s"); }, p, "/s: exists and is not a group");
  expect_io_error([&] { w.write_scalar("/s/below", 2.0); }, p, "/s/below: cannot create dataset");
  expect_io_error([&] { w.set_attr("/missing", "a", Attr{1.0}); }, p, "/missing: no such object");
  expect_io_error([&] { w.write_string("/nul", std::string("a\0b", 3)); }, p, "/nul: string contains a NUL byte");
  expect_io_error([&] { w.write_time_series("/observables/t", {0, 1}, {0.0}, {1.0, 2.0}); }, p, "2 steps but 1 times");
  expect_io_error([&] { w.write_time_series("/observables/t", {0}, {0.0}, {1.0}, 2); }, p, "1 values for 1 steps");
  expect_io_error([&] { w.write_time_series("/observables/t", {0}, {0.0}, {1.0}, 0); }, p, "width must be >= 1");
  expect_io_error([&] { w.write_scalar("", 1.0); }, p, "empty object path");
}

// --- reader errors --------------------------------------------------------------------------

class H5mdReaderErrors : public TempDirTest {};

TEST_F(H5mdReaderErrors, MissingFile) {
  const auto p = dir_ / "absent.h5";
  expect_io_error([&] { H5Reader r(p); }, p, "no such file");
}

TEST_F(H5mdReaderErrors, DirectoryInsteadOfFile) {
  expect_io_error([&] { H5Reader r(dir_); }, dir_, "is a directory");
}

TEST_F(H5mdReaderErrors, EmptyFile) {
  const auto p = dir_ / "empty.h5";
  write_bytes(p, "");
  expect_io_error([&] { H5Reader r(p); }, p, "not a readable HDF5 file");
}

TEST_F(H5mdReaderErrors, TextFile) {
  const auto p = dir_ / "notes.h5";
  write_bytes(p, "step,time,value\n0,0.0,1.0\n1,0.1,0.9\n");
  expect_io_error([&] { H5Reader r(p); }, p, "not a readable HDF5 file");
}

TEST_F(H5mdReaderErrors, TruncatedCopies) {
  const auto good = dir_ / "good.h5";
  write_minimal_run(good);
  const std::string bytes = read_bytes(good);
  ASSERT_GT(bytes.size(), 1000u);
  for (const std::size_t keep : {bytes.size() / 2, bytes.size() - 1, std::size_t{100}, std::size_t{8}}) {
    SCOPED_TRACE(keep);
    const auto p = dir_ / ("cut_" + std::to_string(keep) + ".h5");
    write_bytes(p, bytes.substr(0, keep));
    expect_io_error([&] { H5Reader r(p); }, p, "not a readable HDF5 file");
  }
}

TEST_F(H5mdReaderErrors, GarbageAfterHdf5Signature) {
  const std::string signature("\x89HDF\r\n\x1a\n", 8);
  for (unsigned seed = 1; seed <= 32; ++seed) {
    SCOPED_TRACE(seed);
    std::mt19937 rng(seed);
    std::string bytes = signature;
    for (int i = 0; i < 4096; ++i) bytes += static_cast<char>(rng() & 0xff);
    const auto p = dir_ / ("garbage_" + std::to_string(seed) + ".h5");
    write_bytes(p, bytes);
    expect_io_error([&] { H5Reader r(p); }, p, "not a readable HDF5 file");
  }
}

TEST_F(H5mdReaderErrors, ForeignHdf5WithoutH5md) {
  const auto p = dir_ / "foreign.h5";
  {
    RawFile f(p);
    f.group("/data");
  }
  expect_io_error([&] { H5Reader r(p); }, p, "not an edmd run file (no /h5md group)");
}

TEST_F(H5mdReaderErrors, H5mdFromAnotherCreator) {
  const auto p = dir_ / "lammps.h5";
  write_foreign_h5md(p, "LAMMPS");
  expect_io_error([&] { H5Reader r(p); }, p, "not an edmd run file (created by 'LAMMPS')");
}

TEST_F(H5mdReaderErrors, H5mdWithoutCreator) {
  const auto p = dir_ / "nocreator.h5";
  {
    RawFile f(p);
    f.group("/h5md");
  }
  expect_io_error([&] { H5Reader r(p); }, p, "not an edmd run file (no /h5md/creator)");
  const auto q = dir_ / "noname.h5";
  {
    RawFile f(q);
    f.group("/h5md");
    f.group("/h5md/creator");
  }
  expect_io_error([&] { H5Reader r(q); }, q, "not an edmd run file (no readable /h5md/creator name)");
}

TEST_F(H5mdReaderErrors, WrongObjectsAndTypes) {
  const auto p = dir_ / "run.h5";
  {
    H5Writer w(p);
    w.write_h5md_header("v");
    w.write_string("/parameters/name", "edmd");
    w.write("/d2", std::vector<double>{1, 2, 3, 4}, {2, 2});
    w.write("/i1", std::vector<std::int64_t>{1, 2}, {2});
    w.set_attr("/d2", "s", Attr{std::string("text")});
    w.set_attr("/d2", "v", Attr{std::vector<double>{1, 2}});
    w.set_attr("/d2", "f", Attr{0.5});
    w.commit();
  }
  H5Reader r(p);
  expect_io_error([&] { r.read_doubles("/nope"); }, p, "/nope: no such object");
  expect_io_error([&] { r.read_doubles("/nope/deeper"); }, p, "/nope/deeper: no such object");
  expect_io_error([&] { r.read_scalar("/nope"); }, p, "/nope: no such object");
  expect_io_error([&] { r.read_doubles("/parameters/name"); }, p, "/parameters/name: stored as string, not a number");
  expect_io_error([&] { r.read_ints("/parameters/name"); }, p, "stored as string, not an integer");
  expect_io_error([&] { r.read_scalar("/parameters/name"); }, p, "stored as string");
  expect_io_error([&] { r.read_string("/d2"); }, p, "/d2: stored as float, not a string");
  expect_io_error([&] { r.read_ints("/d2"); }, p, "/d2: stored as float, not an integer");
  expect_io_error([&] { r.read_scalar("/d2"); }, p, "/d2: expected one value, found 4");
  expect_io_error([&] { r.read_doubles("/parameters"); }, p, "/parameters: not a dataset");
  expect_io_error([&] { r.read_string("/h5md"); }, p, "/h5md: not a dataset");
  expect_io_error([&] { r.list("/d2"); }, p, "/d2: not a group");
  expect_io_error([&] { r.list("/nope"); }, p, "/nope: no such object");
  expect_io_error([&] { r.attr_double("/d2", "missing"); }, p, "/d2 attribute 'missing': no such attribute");
  expect_io_error([&] { r.attr_double("/nope", "x"); }, p, "no such object");
  expect_io_error([&] { r.has_attr("/nope", "x"); }, p, "/nope: no such object");
  expect_io_error([&] { r.attr_double("/d2", "s"); }, p, "/d2 attribute 's': stored as string, not a number");
  expect_io_error([&] { r.attr_string("/d2", "v"); }, p, "stored as float, not a string");
  expect_io_error([&] { r.attr_double("/d2", "v"); }, p, "expected one value, found 2");
  expect_io_error([&] { r.attr_int("/d2", "f"); }, p, "stored as float, not an integer");
  expect_io_error([&] { r.attr_ints("/d2", "s"); }, p, "not an integer");
  // Rank is not checked by the reader: any rank comes back flattened, with its shape.
  std::vector<std::size_t> dims;
  EXPECT_EQ(r.read_doubles("/d2", &dims), (std::vector<double>{1, 2, 3, 4}));
  EXPECT_EQ(dims, (std::vector<std::size_t>{2, 2}));
  EXPECT_EQ(r.read_doubles("/d2"), (std::vector<double>{1, 2, 3, 4}));
}

// The CLI shows only our message; HDF5's multi-line error stack on stderr would bury it.
TEST_F(H5mdReaderErrors, Hdf5PrintsNothing) {
  // Printing is switched back on before each call, as another library in the process might do.
  const auto print_errors = [] { H5Eset_auto2(H5E_DEFAULT, reinterpret_cast<H5E_auto2_t>(H5Eprint2), stderr); };
  const auto good = dir_ / "good.h5";
  write_minimal_run(good);
  const auto cut = dir_ / "cut.h5";
  write_bytes(cut, read_bytes(good).substr(0, fs::file_size(good) / 2));
  ::testing::internal::CaptureStderr();
  print_errors();
  EXPECT_THROW(H5Reader{cut}, IoError);
  print_errors();
  H5Reader r(good);
  EXPECT_THROW(r.read_doubles("/nope"), IoError);
  print_errors();
  EXPECT_THROW(r.read_ints("/parameters/value"), IoError);
  {
    H5Writer w(dir_ / "w.h5");
    w.write_scalar("/x", 1.0);
    print_errors();
    EXPECT_THROW(w.write_scalar("/x/y", 1.0), IoError);
  }
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
}

TEST_F(H5mdReaderErrors, MovedFromReaderThrows) {
  const auto p = dir_ / "run.h5";
  write_minimal_run(p);
  H5Reader a(p);
  H5Reader b(std::move(a));
  EXPECT_EQ(b.read_scalar("/parameters/value"), 1.0);
  EXPECT_THROW(a.read_scalar("/parameters/value"), IoError);  // NOLINT(bugprone-use-after-move,clang-analyzer-cplusplus.Move): the moved-from state is what is tested
}

}  // namespace
