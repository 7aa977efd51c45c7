#include "starfix/core/time.hpp"

#include <erfa.h>
#include <gtest/gtest.h>

#include <stdexcept>

namespace starfix {
namespace {

TEST(Time, J2000IsNoonTT) {
  // J2000.0 = 2000-01-01 12:00:00 TT, when TT - UTC = 32.184 + 32 leap seconds = 64.184 s.
  const Epoch j2000 = Epoch::from_tt({kJ2000Jd, 0.0});
  EXPECT_NEAR(j2000.tt().jd() - kJ2000Jd, 0.0, 1e-12);
  EXPECT_EQ(j2000.iso8601_utc(3), "2000-01-01T11:58:55.816");
  EXPECT_NEAR(j2000.tt_minus_utc_s(), 64.184, 1e-6);
  EXPECT_NEAR(j2000.julian_year_tt(), 2000.0, 1e-12);
  // The default epoch is J2000.0 too.
  EXPECT_NEAR(Epoch().seconds_since(j2000), 0.0, 1e-6);
}

TEST(Time, LaunchEpochScales) {
  const Epoch t = Epoch::parse_utc("2015-01-01T00:00:00Z");
  EXPECT_DOUBLE_EQ(t.utc().jd(), 2457023.5);      // JD of 2015-01-01 0h UTC
  EXPECT_NEAR(t.tt_minus_utc_s(), 67.184, 1e-6);  // 35 leap seconds + 32.184 s
  // SI seconds since J2000.0 (TT): the TT interval, 2015-01-01 0h UTC being 67.184 s later in TT.
  EXPECT_NEAR(t.seconds_since(Epoch::from_tt({kJ2000Jd, 0.0})), (2457023.5 - kJ2000Jd) * 86400.0 + 67.184, 1e-4);
  // TDB - TT is periodic with amplitude 1.66 ms.
  const double tdb_tt_s = ((t.tdb().jd1 - t.tt().jd1) + (t.tdb().jd2 - t.tt().jd2)) * 86400.0;
  EXPECT_LT(std::abs(tdb_tt_s), 1.7e-3);
  EXPECT_NE(tdb_tt_s, 0.0);
}

TEST(Time, AgreesWithErfaLeapSecondTable) {
  for (int year = 1990; year <= 2020; ++year) {
    double dat = 0.0;
    ASSERT_GE(eraDat(year, 7, 1, 0.0, &dat), 0);
    const Epoch t = Epoch::from_utc({year, 7, 1, 0, 0, 0.0});
    EXPECT_NEAR(t.tt_minus_utc_s(), dat + 32.184, 1e-6) << year;
  }
}

TEST(Time, SecondsAcrossALeapSecond) {
  // 2015-06-30 had a leap second (23:59:60): two SI seconds after 23:59:59 is 00:00:00 the next day.
  const Epoch before = Epoch::parse_utc("2015-06-30T23:59:59");
  EXPECT_EQ(before.plus_seconds(2.0).iso8601_utc(0), "2015-07-01T00:00:00");
  EXPECT_EQ(before.plus_seconds(1.0).iso8601_utc(0), "2015-06-30T23:59:60");
  EXPECT_NEAR(Epoch::parse_utc("2015-07-01T00:00:00").seconds_since(before), 2.0, 1e-6);
}

TEST(Time, PlusSecondsIsExactOverAFlight) {
  const Epoch t0 = Epoch::parse_utc("2015-01-01T00:00:00");
  const Epoch t1 = t0.plus_seconds(2700.0);
  EXPECT_NEAR(t1.seconds_since(t0), 2700.0, 1e-6);
  EXPECT_EQ(t1.iso8601_utc(3), "2015-01-01T00:45:00.000");
  const CalendarUtc c = t1.calendar_utc();
  EXPECT_EQ(c.minute, 45);
  EXPECT_NEAR(c.second, 0.0, 1e-6);
}

TEST(Time, ParsesIso8601Forms) {
  const Epoch a = Epoch::parse_utc("2015-01-01T12:34:56.5Z");
  const Epoch b = Epoch::parse_utc("2015-01-01 12:34:56.500");
  EXPECT_NEAR(a.seconds_since(b), 0.0, 1e-6);
  EXPECT_NEAR(a.seconds_since(Epoch::parse_utc("2015-01-01T00:00:00")), 12 * 3600 + 34 * 60 + 56.5, 1e-5);
}

TEST(Time, RejectsMalformedTimes) {
  for (const char* bad : {"2015-01-01", "2015-13-01T00:00:00", "2015-01-32T00:00:00", "2015-01-01T25:00:00",
                          "2015-01-01T00:00:00junk", "yesterday"}) {
    try {
      Epoch::parse_utc(bad);
      ADD_FAILURE() << "accepted " << bad;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("UTC"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace starfix
