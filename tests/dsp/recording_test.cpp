#include "dsp/recording.h"

#include "dsp/format.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

namespace vgdr::dsp {
namespace {
namespace fs = std::filesystem;
using ::testing::AllOf;
using ::testing::HasSubstr;

class RecordingFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("vgdr_dsp_" + std::to_string(::getpid()) + "_" + info->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }
  // A header + `n` rows at 10 Hz: time_s,load_N,extra.
  static std::string rows(std::size_t n, double fs_hz = 10.0) {
    std::string s;
    for (std::size_t i = 0; i < n; ++i)
      s += std::to_string(i / fs_hz) + "," + std::to_string(1.0 + 0.01 * i) + "\n";
    return s;
  }
  // Expects load_recording(path) to throw std::runtime_error containing every substring.
  static void expect_error(const fs::path& p, const LoadOptions& o, const std::vector<std::string>& parts) {
    try {
      load_recording(p, o);
      ADD_FAILURE() << "no error for " << p;
    } catch (const std::runtime_error& e) {
      for (const auto& part : parts) EXPECT_THAT(e.what(), HasSubstr(part));
    }
  }
  LoadOptions short_ok() const {
    LoadOptions o;
    o.min_duration_s = 0.0;
    return o;
  }
  fs::path dir_;
};

TEST_F(RecordingFiles, RoundTripIsExact) {
  Recording r;
  r.sample_rate_hz = 2000.0;
  r.start_time_s = 12.5;
  r.unit = LoadUnit::kilogram;
  r.speed_rpm = 15.0;
  r.source = "unit test";
  for (int i = 0; i < 30000; ++i) r.load.push_back(std::sin(0.001 * i) * 1.2345678901234567 + 1e-300);
  std::vector<double> truth;
  for (int i = 0; i < 30000; ++i) truth.push_back(i * 1e-7);
  r.extra_channels.emplace_back("com_x_m", truth);
  const fs::path p = dir_ / "round.csv";
  write_recording_csv(p, r);
  const Recording back = load_recording(p);
  EXPECT_EQ(back.load, r.load);  // bit-exact
  EXPECT_NEAR(back.sample_rate_hz, 2000.0, 1e-9);
  EXPECT_DOUBLE_EQ(back.start_time_s, 12.5);
  EXPECT_EQ(back.unit, LoadUnit::kilogram);
  EXPECT_EQ(back.load_column_name, "load_kg");
  ASSERT_TRUE(back.speed_rpm.has_value());
  EXPECT_DOUBLE_EQ(*back.speed_rpm, 15.0);
  ASSERT_EQ(back.extra_channels.size(), 1u);
  EXPECT_EQ(back.extra_channels[0].first, "com_x_m");
  EXPECT_EQ(back.extra_channels[0].second, truth);
  EXPECT_EQ(back.source, p.string());
}

TEST_F(RecordingFiles, Loads200000Lines) {
  Recording r;
  r.sample_rate_hz = 2000.0;
  for (int i = 0; i < 200000; ++i) r.load.push_back(20.0 + 1e-3 * std::sin(0.01 * i));
  const fs::path p = dir_ / "big.csv";
  write_recording_csv(p, r);
  const Recording back = load_recording(p);
  EXPECT_EQ(back.load.size(), 200000u);
  EXPECT_NEAR(back.duration_s(), 100.0, 1e-9);
  EXPECT_EQ(back.load, r.load);
}

TEST_F(RecordingFiles, CommentsSpeedUnitsAndExtraColumns) {
  const auto p = write("c.csv",
                       "# GDR run 7\n# speed_rpm = 10\n\n time_s , load_lbf, temp_C\r\n"
                       "0,1,20\n0.5,2,20\n# mid-file comment\n1.0,+3,21\n");
  const Recording r = load_recording(p, short_ok());
  EXPECT_EQ(r.unit, LoadUnit::pound_force);
  EXPECT_DOUBLE_EQ(r.sample_rate_hz, 2.0);
  EXPECT_DOUBLE_EQ(*r.speed_rpm, 10.0);
  ASSERT_EQ(r.load.size(), 3u);
  EXPECT_DOUBLE_EQ(r.load[2], 3.0);
  ASSERT_EQ(r.extra_channels.size(), 1u);
  EXPECT_EQ(r.extra_channels[0].first, "temp_C");
  const auto n = to_newtons(r);
  EXPECT_NEAR(n[0], 4.4482216152605, 1e-13);
}

TEST_F(RecordingFiles, MetadataLinesAreKeptAndWrittenBack) {
  const auto p = write("m.csv",
                       "# vgdr recording\n# source = somewhere\n# speed_rpm = 10\n# rig = fnv1a-00ff\n"
                       "#bed_mass_kg=0.015 \n# a note without an equals sign\n# bad key! = 1\ntime_s,load_N\n0,1\n0.5,2\n");
  const Recording r = load_recording(p, short_ok());
  using Item = std::pair<std::string, std::string>;
  EXPECT_EQ(r.metadata, (std::vector<Item>{{"rig", "fnv1a-00ff"}, {"bed_mass_kg", "0.015"}}));
  const fs::path q = dir_ / "m2.csv";
  write_recording_csv(q, r);
  EXPECT_EQ(load_recording(q, short_ok()).metadata, r.metadata);
  Recording bad = r;
  bad.metadata.push_back({"two words", "x"});
  EXPECT_THROW(write_recording_csv(dir_ / "bad.csv", bad), std::invalid_argument);
  bad.metadata.back() = {"note", "two\nlines"};
  EXPECT_THROW(write_recording_csv(dir_ / "bad.csv", bad), std::invalid_argument);
}

TEST_F(RecordingFiles, HeaderlessOneAndTwoColumns) {
  const auto two = write("two.csv", "0,5\n0.001,6\n0.002,7\n");
  const Recording r2 = load_recording(two, short_ok());
  EXPECT_NEAR(r2.sample_rate_hz, 1000.0, 1e-9);
  EXPECT_EQ(r2.load_column_name, "load_N");
  const auto one = write("one.csv", "5\n6\n7\n8\n");
  LoadOptions o = short_ok();
  o.sample_rate_hz = 4.0;
  o.default_unit = LoadUnit::counts;
  const Recording r1 = load_recording(one, o);
  EXPECT_DOUBLE_EQ(r1.sample_rate_hz, 4.0);
  EXPECT_DOUBLE_EQ(r1.duration_s(), 1.0);
  EXPECT_EQ(r1.unit, LoadUnit::counts);
  const auto n = to_newtons(r1, CountsCalibration{0.5, 4.0});
  EXPECT_DOUBLE_EQ(n[0], 0.5);
  EXPECT_DOUBLE_EQ(n[3], 2.0);
  try {
    to_newtons(r1);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("counts_calibration"));
  }
  expect_error(one, short_ok(), {"one.csv", "sample rate is required"});
}

TEST_F(RecordingFiles, NonMonotonicTimeNamesTheLine) {
  const auto p = write("mono.csv", "time_s,load_N\n0,1\n0.1,1\n0.1,1\n0.3,1\n");
  expect_error(p, short_ok(), {"mono.csv:4:", "time_s is not increasing"});
}

TEST_F(RecordingFiles, IrregularTimeStepNamesTheLineAndTolerance) {
  std::string text = "time_s,load_N\n";
  for (int i = 0; i < 100; ++i) text += std::to_string(i == 50 ? 5.03 : i * 0.1) + ",1\n";
  const auto p = write("jitter.csv", text);
  expect_error(p, short_ok(), {"jitter.csv:52:", "irregular time step", "max_time_jitter = 0.001"});
  LoadOptions loose = short_ok();
  loose.max_time_jitter = 0.5;
  EXPECT_NO_THROW(load_recording(p, loose));
}

TEST(TimeAxis, RateAndStartFromUniformTimes) {
  const std::vector<double> t = {2.0, 2.1, 2.2, 2.3, 2.4};
  const TimeAxis a = time_axis(t, LoadOptions{});
  EXPECT_DOUBLE_EQ(a.start_time_s, 2.0);
  EXPECT_NEAR(a.sample_rate_hz, 10.0, 1e-9);
}

TEST(TimeAxis, IrregularStepNamesTheSampleAsTheFileReaderNamesTheLine) {
  std::vector<double> t;
  for (int i = 0; i < 100; ++i) t.push_back(i == 50 ? 5.03 : i * 0.1);
  const TimeAxisCheck c = check_time_axis(t, LoadOptions{});
  ASSERT_TRUE(c.error_sample.has_value());
  EXPECT_EQ(*c.error_sample, 50u);
  EXPECT_THAT(c.error, AllOf(HasSubstr("irregular time step"), HasSubstr("max_time_jitter = 0.001")));
  EXPECT_THAT([&] { time_axis(t, LoadOptions{}); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("time_s[50]: irregular time step")));
}

TEST(TimeAxis, OneSampleNeedsTheRateAndAGivenRateMustAgree) {
  const std::vector<double> one = {0.5};
  EXPECT_THAT([&] { time_axis(one, LoadOptions{}); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("a single sample gives no sample rate")));
  LoadOptions o;
  o.sample_rate_hz = 20.0;
  EXPECT_DOUBLE_EQ(time_axis(one, o).sample_rate_hz, 20.0);
  const std::vector<double> t = {0.0, 0.1, 0.2};
  EXPECT_THAT([&] { time_axis(t, o); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("disagrees with sample_rate_hz = 20 Hz")));
}

TEST_F(RecordingFiles, DroppedSampleIsIrregular) {
  std::string text = "time_s,load_N\n";
  for (int i = 0; i < 100; ++i)
    if (i != 70) text += std::to_string(i * 0.1) + ",1\n";
  expect_error(write("drop.csv", text), short_ok(), {"drop.csv:72:", "irregular time step"});
}

TEST_F(RecordingFiles, NanAndInfAreRejected) {
  expect_error(write("nan.csv", "time_s,load_N\n0,1\n0.1,nan\n"), short_ok(),
               {"nan.csv:3:", "field 2 (load_N) is not finite: 'nan'"});
  expect_error(write("inf.csv", "time_s,load_N\n0,1\n0.1,1\n0.2,-inf\n"), short_ok(),
               {"inf.csv:4:", "not finite"});
}

TEST_F(RecordingFiles, NonNumericFieldIsRejected) {
  expect_error(write("text.csv", "time_s,load_N\n0,1\n0.1,1.2.3\n"), short_ok(),
               {"text.csv:3:", "field 2 (load_N) is not a number: '1.2.3'"});
  expect_error(write("empty_field.csv", "time_s,load_N\n0,1\n0.1,\n"), short_ok(),
               {"empty_field.csv:3:", "is not a number: ''"});
  expect_error(write("speed.csv", "# speed_rpm = fast\ntime_s,load_N\n0,1\n"), short_ok(),
               {"speed.csv:1:", "speed_rpm"});
}

TEST_F(RecordingFiles, WrongColumnCountIsRejected) {
  expect_error(write("cols.csv", "time_s,load_N,extra\n0,1,2\n0.1,1\n"), short_ok(),
               {"cols.csv:3:", "expected 3 fields, found 2"});
  expect_error(write("three.csv", "0,1,2\n"), short_ok(), {"three.csv:1:", "1 (load) or 2 (time_s, load)"});
}

TEST_F(RecordingFiles, HeaderProblemsAreRejected) {
  expect_error(write("noload.csv", "time_s,force\n0,1\n"), short_ok(), {"noload.csv:1:", "no load column"});
  expect_error(write("unit.csv", "time_s,load_grams\n0,1\n"), short_ok(),
               {"unit.csv:1:", "cannot tell the unit of load column 'load_grams'"});
  expect_error(write("two_loads.csv", "time_s,load_N,load_kg\n0,1,1\n"), short_ok(),
               {"two_loads.csv:1:", "several load columns (load_N, load_kg)"});
  expect_error(write("dup.csv", "time_s,load_N,time_s\n0,1,1\n"), short_ok(), {"duplicate header column 'time_s'"});
  LoadOptions pick = short_ok();
  pick.load_column = "load_kg";
  const Recording r = load_recording(write("pick.csv", "time_s,load_N,load_kg\n0,1,2\n1,1,3\n"), pick);
  EXPECT_EQ(r.unit, LoadUnit::kilogram);
  EXPECT_DOUBLE_EQ(r.load[1], 3.0);
  EXPECT_EQ(r.extra_channels[0].first, "load_N");
  EXPECT_NO_THROW(validate(r));  // still analysable
  EXPECT_THAT([&] { write_recording_csv(dir_ / "out.csv", r); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("reserved column names")));
}

TEST_F(RecordingFiles, TooShortAndEmptyAreRejected) {
  LoadOptions o;  // min_duration_s = 10 s
  expect_error(write("short.csv", "time_s,load_N\n" + rows(50)), o,
               {"short.csv:", "record too short: 50 samples at 10 Hz = 5 s < min_duration_s = 10 s"});
  EXPECT_NO_THROW(load_recording(write("long.csv", "time_s,load_N\n" + rows(100)), o));
  // Exactly 10 s at 2 kHz: the rate read back from the time column is 2000.0000000000002 Hz, so n / fs
  // is 9.999999999999998 s; that is not "too short" (kRecordDurationRelativeTolerance).
  const Recording exact = load_recording(write("exact.csv", "time_s,load_N\n" + rows(20000, 2000.0)), o);
  EXPECT_LT(double(exact.load.size()) / exact.sample_rate_hz, 10.0);
  expect_error(write("empty.csv", "# nothing\ntime_s,load_N\n"), o, {"empty.csv: no data rows"});
  expect_error(dir_ / "missing.csv", o, {"missing.csv: cannot open"});
}

TEST_F(RecordingFiles, SampleRateOptionMustAgreeWithTimeColumn) {
  LoadOptions o = short_ok();
  o.sample_rate_hz = 20.0;
  expect_error(write("rate.csv", "time_s,load_N\n" + rows(20)), o, {"rate.csv:", "disagrees with sample_rate_hz = 20"});
  o.sample_rate_hz = 10.0;
  EXPECT_NO_THROW(load_recording(dir_ / "rate.csv", o));
}

TEST(RecordingValidate, RejectsBadRecordsAndOptionsByFieldName) {
  Recording r;
  r.sample_rate_hz = 0;
  r.load = {1, 2};
  EXPECT_THAT([&] { validate(r); }, ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("recording.sample_rate_hz")));
  r.sample_rate_hz = 10;
  r.extra_channels.emplace_back("x", std::vector<double>{1});
  EXPECT_THAT([&] { validate(r); }, ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("extra_channels['x'] has 1 samples")));
  LoadOptions o;
  o.max_time_jitter = 0;
  EXPECT_THAT([&] { validate(o); }, ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("max_time_jitter")));
  EXPECT_THAT([&] { validate(CountsCalibration{0.0, 0.0}); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("counts_calibration.newtons_per_count")));
}

// The case: a 2000 Hz recording with one sample of 1e308 N is refused naming the file, the
// line, the value and the plausible range (the MAD rule; with it off, the absolute bound).
TEST_F(RecordingFiles, AbsurdSampleIsRefusedNamingLineValueAndPlausibleRange) {
  std::string text = "time_s,load_N\n";
  for (int i = 0; i < 2000; ++i)
    text += format_number(i / 2000.0) + "," + (i == 700 ? std::string("1e308") : format_number(5.0 + 0.01 * (i % 7))) + "\n";
  const fs::path p = write("absurd.csv", text);
  expect_error(p, short_ok(), {"absurd.csv:702: load_N = 1e+308 must be in the plausible range [", "] N (median 5.03 N",
                               "max_deviation_mads = 1000 x MAD 0.02 N", "--max-abs-load"});
  LoadOptions no_mad = short_ok();
  no_mad.max_deviation_mads = 0.0;
  expect_error(p, no_mad, {"absurd.csv:702: load_N = 1e+308 must be in the plausible range [-1e+12, 1e+12] N (|load| <= max_abs_load = 1e+12; the MAD rule is off"});
}

// A spike far below the absolute bound but 1e5 MADs from the median is refused; turning the MAD rule
// off accepts it.
TEST_F(RecordingFiles, SpikeBeyondTheMadRuleIsRefusedUnlessTheRuleIsOff) {
  std::string text = "time_s,load_kg\n";
  for (int i = 0; i < 100; ++i) text += format_number(i / 10.0) + "," + (i == 50 ? "3e3" : format_number(2.0 + 0.01 * (i % 5))) + "\n";
  const fs::path p = write("spike.csv", text);
  expect_error(p, short_ok(), {"spike.csv:52: load_kg = 3000 must be in the plausible range [-7.98, 12.02] kg"});
  LoadOptions off = short_ok();
  off.max_deviation_mads = 0.0;
  EXPECT_EQ(load_recording(p, off).load[50], 3e3);
}

TEST(PlausibleLoadRange, MedianPlusMinusMadsWithinTheAbsoluteBound) {
  LoadOptions o;
  const PlausibleLoadRange r = plausible_load_range({1.0, 2.0, 3.0, 4.0, 100.0}, o);
  EXPECT_EQ(r.median, 3.0);
  EXPECT_EQ(r.mad, 1.0);  // deviations 2, 1, 0, 1, 97
  EXPECT_EQ(r.lo, 3.0 - 1e3);
  EXPECT_EQ(r.hi, 3.0 + 1e3);
  // More than half the samples equal (MAD 0): only the absolute bound.
  const PlausibleLoadRange flat = plausible_load_range({5.0, 5.0, 5.0, 7.0}, o);
  EXPECT_EQ(flat.mad, 0.0);
  EXPECT_EQ(flat.lo, -1e12);
  EXPECT_EQ(flat.hi, 1e12);
  o.max_abs_load = 10.0;
  EXPECT_EQ(plausible_load_range({1.0, 2.0, 3.0, 4.0, 100.0}, o).hi, 10.0);
  EXPECT_THROW(plausible_load_range({}, o), std::invalid_argument);
  o.max_abs_load = 0.0;
  EXPECT_THAT([&] { validate(o); }, ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("max_abs_load = 0 must be")));
  o.max_abs_load = 1.0;
  o.max_deviation_mads = std::nan("");
  EXPECT_THAT([&] { validate(o); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("max_deviation_mads = nan must be")));
}

TEST(ParseRecording, ReadsTextNamingItsSource) {
  LoadOptions o;
  o.min_duration_s = 0.0;
  const Recording r = parse_recording("time_s,load_N\n0,1\n0.5,2\n", "memory", o);
  EXPECT_EQ(r.source, "memory");
  EXPECT_EQ(r.sample_rate_hz, 2.0);
  EXPECT_THAT([] { parse_recording("time_s,load_N\n0,x\n", "memory"); },
              ::testing::ThrowsMessage<std::runtime_error>(HasSubstr("memory:2: ")));
}

}  // namespace
}  // namespace vgdr::dsp
