#include "starfix/core/time.hpp"

#include <erfa.h>

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace starfix {
namespace {

// ERFA returns +1 for "dubious year" (outside the leap-second table's reliable span): still usable.
void check_erfa(int status, const char* what) {
  if (status < 0)
    throw std::invalid_argument(std::string("ERFA ") + what + " failed with status " + std::to_string(status));
}

JulianDate normalized(double jd1, double jd2) {
  // Keep jd2 within a day so the fraction keeps its precision.
  const double whole = std::floor(jd2);
  return {jd1 + whole, jd2 - whole};
}

}  // namespace

Epoch Epoch::from_utc(const CalendarUtc& c) {
  double u1 = 0.0, u2 = 0.0;
  const int s = eraDtf2d("UTC", c.year, c.month, c.day, c.hour, c.minute, c.second, &u1, &u2);
  if (s < 0) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%06.3f", c.year, c.month, c.day, c.hour, c.minute,
                  c.second);
    throw std::invalid_argument(std::string("invalid UTC date/time ") + buf);
  }
  double t1 = 0.0, t2 = 0.0;
  check_erfa(eraUtctai(u1, u2, &t1, &t2), "eraUtctai");
  return Epoch(normalized(t1, t2));
}

Epoch Epoch::parse_utc(std::string_view text) {
  CalendarUtc c;
  const std::string s(text);
  char sep = 0;
  int consumed = 0;
  const int n = std::sscanf(s.c_str(), "%d-%d-%d%c%d:%d:%lf%n", &c.year, &c.month, &c.day, &sep, &c.hour, &c.minute,
                            &c.second, &consumed);
  const bool tail_ok = n == 7 && (consumed == static_cast<int>(s.size()) ||
                                  (consumed + 1 == static_cast<int>(s.size()) && (s.back() == 'Z' || s.back() == 'z')));
  if (!tail_ok || (sep != 'T' && sep != ' ')) {
    throw std::invalid_argument("invalid ISO-8601 UTC time '" + s + "' (expected YYYY-MM-DDTHH:MM:SS[.fff][Z])");
  }
  // UTC with leap seconds, precession-nutation and the catalogue's proper motions hold for recent centuries; ERFA
  // calls years far outside "dubious" and still returns a date.
  if (c.year < 1900 || c.year > 2200)
    throw std::invalid_argument("UTC time '" + s + "': year " + std::to_string(c.year) +
                                " is outside 1900-2200, where starfix's time scales and Earth orientation hold");
  return from_utc(c);
}

Epoch Epoch::from_tt(JulianDate tt) {
  double t1 = 0.0, t2 = 0.0;
  check_erfa(eraTttai(tt.jd1, tt.jd2, &t1, &t2), "eraTttai");
  return Epoch(normalized(t1, t2));
}

Epoch Epoch::plus_seconds(double dt_s) const {
  return Epoch(normalized(tai_.jd1, tai_.jd2 + dt_s / kSecondsPerDay));
}

double Epoch::seconds_since(const Epoch& other) const {
  return ((tai_.jd1 - other.tai_.jd1) + (tai_.jd2 - other.tai_.jd2)) * kSecondsPerDay;
}

JulianDate Epoch::utc() const {
  JulianDate u;
  check_erfa(eraTaiutc(tai_.jd1, tai_.jd2, &u.jd1, &u.jd2), "eraTaiutc");
  return u;
}

JulianDate Epoch::tt() const {
  JulianDate t;
  check_erfa(eraTaitt(tai_.jd1, tai_.jd2, &t.jd1, &t.jd2), "eraTaitt");
  return t;
}

JulianDate Epoch::tdb() const {
  const JulianDate t = tt();
  const JulianDate u = ut1();
  const double ut_frac = std::fmod(u.jd1 - 0.5, 1.0) + u.jd2;  // fraction of the UT1 day from midnight
  const double dtr = eraDtdb(t.jd1, t.jd2, ut_frac - std::floor(ut_frac), 0.0, 0.0, 0.0);
  JulianDate b;
  check_erfa(eraTttdb(t.jd1, t.jd2, dtr, &b.jd1, &b.jd2), "eraTttdb");
  return b;
}

JulianDate Epoch::ut1() const {
  return utc();
}

double Epoch::tt_minus_utc_s() const {
  const JulianDate t = tt();
  const JulianDate u = utc();
  // UTC's quasi-JD stretches a leap-second day; away from one, this difference is exact to rounding.
  return ((t.jd1 - u.jd1) + (t.jd2 - u.jd2)) * kSecondsPerDay;
}

double Epoch::julian_year_tt() const {
  const JulianDate t = tt();
  return eraEpj(t.jd1, t.jd2);
}

CalendarUtc Epoch::calendar_utc() const {
  const JulianDate u = utc();
  int ymd[4] = {0, 0, 0, 0};
  int hmsf[4] = {0, 0, 0, 0};
  constexpr int kDigits = 6;
  check_erfa(eraD2dtf("UTC", kDigits, u.jd1, u.jd2, &ymd[0], &ymd[1], &ymd[2], hmsf), "eraD2dtf");
  CalendarUtc c;
  c.year = ymd[0];
  c.month = ymd[1];
  c.day = ymd[2];
  c.hour = hmsf[0];
  c.minute = hmsf[1];
  c.second = hmsf[2] + hmsf[3] * 1e-6;
  return c;
}

std::string Epoch::iso8601_utc(int decimals) const {
  const JulianDate u = utc();
  int y = 0, mo = 0, d = 0;
  int hmsf[4] = {0, 0, 0, 0};
  check_erfa(eraD2dtf("UTC", decimals, u.jd1, u.jd2, &y, &mo, &d, hmsf), "eraD2dtf");
  char buf[64];
  if (decimals > 0) {
    std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%0*d", y, mo, d, hmsf[0], hmsf[1], hmsf[2], decimals,
                  hmsf[3]);
  } else {
    std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d", y, mo, d, hmsf[0], hmsf[1], hmsf[2]);
  }
  return buf;
}

}  // namespace starfix
