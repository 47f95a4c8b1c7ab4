// The RSD's references (dsp/analysis.h: rsd_reference_value, AnalysisOptions::rsd_reference): each
// divides the same band-passed SD, so the RSDs are in the ratio of their references.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "dsp/analysis.h"
#include "dsp/units.h"

namespace vgdr::dsp {
namespace {
using ::testing::HasSubstr;

constexpr double kFs_hz = 200.0;
constexpr double kOffset_N = 9.3;     // mean reading (dead weight, counterweight, bed share)
constexpr double kAmplitude_N = 0.4;  // a 1 Hz tone on whole periods: band SD = A / sqrt(2)
constexpr double kBedWeight_N = 25.0;

Recording tone_recording() {
  Recording r;
  r.sample_rate_hz = kFs_hz;
  r.source = "tone";
  const std::size_t n = 20 * static_cast<std::size_t>(kFs_hz);
  for (std::size_t i = 0; i < n; ++i)
    r.load.push_back(kOffset_N + kAmplitude_N * std::sin(2.0 * std::numbers::pi * static_cast<double>(i) / kFs_hz));
  return r;
}

double rsd_with(AnalysisOptions o) { return analyze(tone_recording(), o).rsd_percent; }

TEST(RsdReference, EachKindDividesTheSameBandSd) {
  const double sd = kAmplitude_N / std::sqrt(2.0);
  AnalysisOptions o;
  o.bed_weight_N = kBedWeight_N;
  EXPECT_NEAR(rsd_with(o), 100.0 * sd / kBedWeight_N, 1e-9);  // the default with a bed weight
  o.rsd_reference = RsdReference::raw_mean;
  EXPECT_NEAR(rsd_with(o), 100.0 * sd / kOffset_N, 1e-9);
  o.rsd_reference = RsdReference::load_cell_full_scale;
  o.load_cell_full_scale_N = 22.24;
  EXPECT_NEAR(rsd_with(o), 100.0 * sd / 22.24, 1e-9);
  o.rsd_reference = RsdReference::sd_grams;  // the SD in grams of weight
  EXPECT_NEAR(rsd_with(o), sd / kStandardGravity_m_s2 * 1000.0, 1e-9);
  const AnalysisResult r = analyze(tone_recording(), o);
  EXPECT_EQ(r.rsd_reference, RsdReference::sd_grams);
  EXPECT_STREQ(to_string(r.rsd_reference), "sd_grams");
  for (const auto& w : r.warnings) EXPECT_EQ(w.find("no bed weight"), std::string::npos) << w;  // no fallback
  AnalysisOptions none;  // without a bed weight or a reference: the raw mean, with the fallback's warning
  const AnalysisResult fallback = analyze(tone_recording(), none);
  EXPECT_EQ(fallback.rsd_reference, RsdReference::raw_mean);
  bool warned = false;
  for (const auto& w : fallback.warnings) warned = warned || w.find("no bed weight") != std::string::npos;
  EXPECT_TRUE(warned);
}

TEST(RsdReference, TheVolumeSignalChangesOnlyTheUnreferencedSd) {
  const double density = 936.0;
  AnalysisOptions o;
  o.bed_weight_N = kBedWeight_N;
  const double by_weight = rsd_with(o);
  o.density_kg_m3 = density;
  EXPECT_NEAR(rsd_with(o), by_weight, 1e-9 * by_weight);  // bed weight: unchanged by the density
  o.rsd_reference = RsdReference::sd_grams;
  const double grams = rsd_with(o);
  o.density_kg_m3.reset();
  EXPECT_NEAR(rsd_with(o), grams, 1e-9 * grams);  // grams of weight: unchanged too
  o.density_kg_m3 = density;
  o.rsd_reference = RsdReference::sd_cm3;  // the SD of the volume signal in cm^3 = grams / (g/cm^3)
  EXPECT_NEAR(rsd_with(o), grams / (density / 1000.0), 1e-9 * grams);
  const RsdReferenceValue v = rsd_reference_value(o, 0.0);
  EXPECT_EQ(v.kind, RsdReference::sd_cm3);
  EXPECT_DOUBLE_EQ(v.value, kSdCm3ReferenceVolume_m3);
}

TEST(RsdReference, AMissingInputIsAnErrorNamingIt) {
  AnalysisOptions o;
  o.rsd_reference = RsdReference::bed_weight;
  EXPECT_THAT([&] { validate(o); }, ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("bed_weight_N")));
  o.rsd_reference = RsdReference::load_cell_full_scale;
  EXPECT_THAT([&] { validate(o); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("load_cell_full_scale_N")));
  o.rsd_reference = RsdReference::sd_cm3;
  EXPECT_THAT([&] { validate(o); }, ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("density_kg_m3")));
  o.rsd_reference.reset();
  o.load_cell_full_scale_N = -1.0;
  EXPECT_THAT([&] { validate(o); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("load_cell_full_scale_N = -1")));
  // A raw mean of zero asked for explicitly: an error, never an infinite RSD.
  AnalysisOptions raw;
  raw.rsd_reference = RsdReference::raw_mean;
  EXPECT_THROW(rsd_reference_value(raw, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace vgdr::dsp
