// NMEA 0183 reading (checksums, talkers, GGA height, HDT timing, PASHR
// sign, midnight), the pose interpolation (wraps, gaps, outside) and the
// writer's round trip.
#include "recording/nmea.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <utility>

#include "util/input_error.h"

namespace radreg {
namespace {

using ::testing::HasSubstr;

std::string Lines(std::initializer_list<std::string> bodies) {
  std::string out;
  for (const std::string& b : bodies) out += NmeaSentence(b) + "\r\n";
  return out;
}

const double kDay2026 = 20454.0 * 86400.0;  // 2026-01-01 00:00 UTC, s since 1970

// A device or a directory named as the navigation is refused by name
// (/dev/zero would never end, a directory would say "no ZDA").
TEST(Nmea, ADirectoryOrDeviceIsNotAnNmeaLog) {
  for (const auto& [path, what] : {std::pair<std::string, std::string>{"/dev/zero", "/dev/zero: is not a regular file"},
                                   {"/tmp", "/tmp: is a directory, not an NMEA log"}}) {
    try {
      ReadNmea(path, NmeaOptions{});
      ADD_FAILURE() << path << ": no error";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  }
}

TEST(Nmea, CivilDays) {
  EXPECT_EQ(DaysFromCivil(1970, 1, 1), 0);
  EXPECT_EQ(DaysFromCivil(2026, 1, 1), 20454);
  EXPECT_EQ(DaysFromCivil(2024, 3, 1) - DaysFromCivil(2024, 2, 28), 2);  // leap year
  int y = 0, m = 0, d = 0;
  CivilFromDays(DaysFromCivil(2000, 2, 29), &y, &m, &d);
  EXPECT_EQ(y * 10000 + m * 100 + d, 20000229);
}

TEST(Nmea, ChecksumIsTheXorOfTheBody) {
  // A sentence from the NMEA literature: $GPGGA,...*47.
  EXPECT_EQ(NmeaSentence("GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,"),
            "$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47");
}

TEST(Nmea, ReadsSentencesOfAnyTalker) {
  const std::string text =
      Lines({"INZDA,235959.00,31,12,2025,00,00", "GNGGA,235959.00,4807.038,N,01131.000,W,2,08,0.9,545.4,M,46.9,M,,",
             "HEHDT,359.5,T", "PASHR,235959.500,10.00,T,1.50,-2.25,0.00,,,,1,1"});
  const NavTrack t = ParseNmea("s.nmea", text);
  EXPECT_EQ(t.skipped.Total(), 0);
  EXPECT_EQ(t.first_zda_day, 20453);
  ASSERT_EQ(t.positions.size(), 1u);
  EXPECT_DOUBLE_EQ(t.positions[0].utc_s, kDay2026 - 1.0);
  EXPECT_DOUBLE_EQ(t.positions[0].position.lat_deg, 48.0 + 7.038 / 60.0);
  EXPECT_DOUBLE_EQ(t.positions[0].position.lon_deg, -(11.0 + 31.0 / 60.0));
  EXPECT_DOUBLE_EQ(t.positions[0].position.height_m, 545.4 + 46.9);  // altitude + geoid separation
  ASSERT_EQ(t.headings.size(), 1u);
  EXPECT_DOUBLE_EQ(t.headings[0].utc_s, kDay2026 - 1.0);  // the GGA's time
  EXPECT_DOUBLE_EQ(t.headings[0].heading_deg, 359.5);
  ASSERT_EQ(t.attitudes.size(), 1u);
  EXPECT_DOUBLE_EQ(t.attitudes[0].utc_s, kDay2026 - 0.5);
  EXPECT_DOUBLE_EQ(t.attitudes[0].roll_deg, -1.5);  // PASHR starboard down -> SPEC starboard up
  EXPECT_DOUBLE_EQ(t.attitudes[0].pitch_deg, -2.25);
  NmeaOptions same_sign;
  same_sign.pashr_roll_sign = 1.0;
  EXPECT_DOUBLE_EQ(ParseNmea("s.nmea", text, same_sign).attitudes[0].roll_deg, 1.5);
}

TEST(Nmea, BadLinesAreCountedAndSkipped) {
  std::string text = Lines({"GPZDA,000000.00,01,01,2026,00,00", "GPGGA,000001.00,4000.0,N,11600.0,E,1,08,0.9,10.0,M,0.0,M,,"});
  std::string corrupt = NmeaSentence("GPGGA,000002.00,4000.0,N,11600.0,E,1,08,0.9,10.0,M,0.0,M,,");
  corrupt[10] = '3';  // the checksum no longer matches
  text += corrupt + "\r\n";
  text += "$GPHDT,10.0,T\r\n";  // no checksum
  text += "garbage\r\n\r\n";
  text += Lines({"GPRMC,000003.00,A,4000.0,N,11600.0,E,0.0,0.0,010126,,", "GPGGA,000004.00,4000.0,N,11600.0,E,0,,,,,,,,",
                 "GPGGA,000005.00,40x0.0,N,11600.0,E,1,08,0.9,10.0,M,0.0,M,,",
                 "GPGGA,000001.00,4000.0,N,11600.0,E,1,08,0.9,10.0,M,0.0,M,,"});
  const NavTrack t = ParseNmea("s.nmea", text);
  EXPECT_EQ(t.positions.size(), 1u);
  EXPECT_EQ(t.skipped.Count("nmea_bad_checksum"), 1);
  EXPECT_THAT(t.skipped.first_message.at("nmea_bad_checksum"), HasSubstr("s.nmea:3: checksum"));
  EXPECT_EQ(t.skipped.Count("nmea_no_checksum"), 1);
  EXPECT_EQ(t.skipped.Count("nmea_not_a_sentence"), 1);
  EXPECT_EQ(t.skipped.Count("nmea_sentence_not_used"), 1);
  EXPECT_EQ(t.skipped.Count("gga_no_fix"), 1);
  EXPECT_EQ(t.skipped.Count("nmea_bad_field"), 1);
  EXPECT_THAT(t.skipped.first_message.at("nmea_bad_field"), HasSubstr("s.nmea:9: GPGGA latitude"));
  EXPECT_EQ(t.skipped.Count("nav_time_not_increasing"), 1);
}

TEST(Nmea, NoZdaIsAnError) {
  EXPECT_THROW(ParseNmea("s.nmea", Lines({"GPGGA,000001.00,4000.0,N,11600.0,E,1,08,0.9,10.0,M,0.0,M,,"})),
               InputError);
}

TEST(Nmea, MidnightRollover) {
  // GGA before the first ZDA and across midnight: each dated to be nearest its ZDA.
  const NavTrack t = ParseNmea(
      "s.nmea", Lines({"GPGGA,235958.00,4000.0,N,11600.0,E,1,08,0.9,10.0,M,0.0,M,,", "GPZDA,235959.00,31,12,2025,00,00",
                       "GPGGA,235959.00,4000.0,N,11600.0,E,1,08,0.9,10.0,M,0.0,M,,",
                       "GPGGA,000000.00,4000.0,N,11600.0,E,1,08,0.9,10.0,M,0.0,M,,",
                       "PASHR,000000.500,0.00,T,0.00,0.00,0.00,,,,1,1",
                       "GPGGA,000001.00,4000.0,N,11600.0,E,1,08,0.9,10.0,M,0.0,M,,"}));
  ASSERT_EQ(t.positions.size(), 4u);
  EXPECT_DOUBLE_EQ(t.positions[0].utc_s, kDay2026 - 2.0);
  EXPECT_DOUBLE_EQ(t.positions[2].utc_s, kDay2026);
  EXPECT_DOUBLE_EQ(t.positions[3].utc_s, kDay2026 + 1.0);
  EXPECT_DOUBLE_EQ(t.attitudes[0].utc_s, kDay2026 + 0.5);
}

TEST(Nmea, InterpolationAcrossWrapsGapsAndOutside) {
  const NavTrack t = ParseNmea(
      "s.nmea",
      Lines({"GPZDA,000000.00,01,01,2026,00,00", "GPGGA,000000.00,4000.0,N,17959.4,E,1,08,0.9,10.0,M,0.0,M,,",
             "GPHDT,359.0,T", "PASHR,000000.000,359.00,T,179.00,-1.00,0.00,,,,1,1",
             "GPGGA,000001.00,4000.6,N,17959.4,W,1,08,0.9,20.0,M,0.0,M,,", "GPHDT,3.0,T",
             "PASHR,000001.000,3.00,T,-179.00,1.00,0.00,,,,1,1",
             "GPGGA,000005.00,4000.6,N,17959.4,W,1,08,0.9,20.0,M,0.0,M,,"}));
  const PoseAt p = InterpolatePose(t, kDay2026 + 0.25, 2.0);
  ASSERT_TRUE(p.position);
  EXPECT_NEAR(p.position->lat_deg, 40.0 + 0.25 * 0.01, 1e-12);
  // 179.99 E to 179.99 W is 0.02 deg east across the antimeridian.
  EXPECT_NEAR(p.position->lon_deg, 179.99 + 0.25 * 0.02, 1e-9);
  EXPECT_NEAR(p.position->height_m, 12.5, 1e-12);
  ASSERT_TRUE(p.heading_deg);
  EXPECT_NEAR(*p.heading_deg, 0.0, 1e-9);  // 359 -> 3 through north, a quarter of the way
  ASSERT_TRUE(p.attitude);
  EXPECT_NEAR(p.attitude->roll_deg, -179.0 - 0.5, 1e-9);  // -179 -> 179 (SPEC roll) through 180
  EXPECT_NEAR(p.attitude->pitch_deg, -0.5, 1e-12);
  // A gap of 4 s between the GGA at 1 s and at 5 s.
  EXPECT_EQ(InterpolatePose(t, kDay2026 + 3.0, 2.0).position_status, NavStatus::kGap);
  EXPECT_TRUE(InterpolatePose(t, kDay2026 + 3.0, 4.0).position);  // not strictly longer
  EXPECT_EQ(InterpolatePose(t, kDay2026 - 0.01, 2.0).position_status, NavStatus::kOutside);
  EXPECT_EQ(InterpolatePose(t, kDay2026 + 5.01, 2.0).position_status, NavStatus::kOutside);
  EXPECT_TRUE(InterpolatePose(t, kDay2026 + 5.0, 2.0).position);  // at the last record
  EXPECT_FALSE(InterpolatePose(t, kDay2026 + 3.0, 2.0).attitude);  // outside the PASHR records
}

TEST(Nmea, WriterRoundTripsToItsDecimals) {
  std::vector<NavSample> samples;
  for (int k = 0; k < 5; ++k) {
    NavSample s;
    s.utc_s = kDay2026 - 2.0 + k;  // across midnight
    s.position = {-33.123456789 + k * 1e-4, -70.987654321 - k * 1e-4, 12.345 + k};
    s.heading_deg = 359.996 + k;
    s.has_attitude = true;
    s.pitch_deg = -1.234;
    s.roll_deg = 2.345;
    samples.push_back(s);
  }
  const NavTrack t = ParseNmea("w.nmea", NmeaText(samples));
  EXPECT_EQ(t.skipped.Total(), 0);
  ASSERT_EQ(t.positions.size(), samples.size());
  ASSERT_EQ(t.headings.size(), samples.size());
  ASSERT_EQ(t.attitudes.size(), samples.size());
  for (size_t k = 0; k < samples.size(); ++k) {
    EXPECT_DOUBLE_EQ(t.positions[k].utc_s, samples[k].utc_s);
    EXPECT_NEAR(t.positions[k].position.lat_deg, samples[k].position.lat_deg, 0.5e-6 / 60.0 + 1e-12);
    EXPECT_NEAR(t.positions[k].position.lon_deg, samples[k].position.lon_deg, 0.5e-6 / 60.0 + 1e-12);
    EXPECT_NEAR(t.positions[k].position.height_m, samples[k].position.height_m, 0.005 + 1e-9);
    double heading_error = std::fmod(t.headings[k].heading_deg - samples[k].heading_deg + 540.0, 360.0) - 180.0;
    EXPECT_LE(std::fabs(heading_error), 0.005 + 1e-9);
    EXPECT_NEAR(t.attitudes[k].pitch_deg, -1.23, 1e-12);
    EXPECT_NEAR(t.attitudes[k].roll_deg, 2.35, 1e-12);  // 2.345 written as PASHR -2.35 (half away from zero)
  }
  EXPECT_EQ(t.first_zda_day, 20453);
}

}  // namespace
}  // namespace radreg
