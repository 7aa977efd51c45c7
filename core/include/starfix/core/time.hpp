#pragma once
// Time scales through ERFA. An Epoch is one instant, held as a two-part TAI Julian date so that adding
// seconds is exact and leap seconds are respected; UTC, TT, TDB and UT1 are derived on demand.
#include <string>
#include <string_view>

namespace starfix {

// Two-part Julian date (jd1 + jd2) as ERFA uses it: jd1 carries the whole days, jd2 the fraction.
struct JulianDate {
  double jd1 = 0.0;
  double jd2 = 0.0;
  double jd() const { return jd1 + jd2; }
};

inline constexpr double kSecondsPerDay = 86400.0;
inline constexpr double kJ2000Jd = 2451545.0;  // 2000-01-01 12:00 TT
inline constexpr double kDaysPerJulianYear = 365.25;

struct CalendarUtc {
  int year = 2000, month = 1, day = 1, hour = 0, minute = 0;
  double second = 0.0;
};

class Epoch {
 public:
  Epoch() = default;  // J2000.0 TT
  static Epoch from_utc(const CalendarUtc& c);
  // ISO-8601 UTC: "YYYY-MM-DDTHH:MM:SS[.fff][Z]" (a space may replace the T). Throws std::invalid_argument
  // naming the text at fault.
  static Epoch parse_utc(std::string_view text);
  static Epoch from_tt(JulianDate tt);

  Epoch plus_seconds(double dt_s) const;
  double seconds_since(const Epoch& other) const;  // this - other, SI seconds

  JulianDate tai() const { return tai_; }
  JulianDate utc() const;
  JulianDate tt() const;
  JulianDate tdb() const;  // TT + the periodic TDB-TT terms (eraDtdb at the geocentre)
  JulianDate ut1() const;  // UT1 = UTC (|DUT1| < 0.9 s is below what the project needs; stated in docs)

  double tt_minus_utc_s() const;
  double julian_year_tt() const;  // Julian epoch (e.g. 2015.0), for catalogue reference epochs
  CalendarUtc calendar_utc() const;
  std::string iso8601_utc(int decimals = 3) const;

 private:
  explicit Epoch(JulianDate tai) : tai_(tai) {}
  JulianDate tai_{kJ2000Jd, -32.184 / kSecondsPerDay};
};

}  // namespace starfix
