#include "starfix/sim/centroid_tune.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>
#include <stdexcept>

#include "starfix/pipeline/sensor_options.hpp"
#include "starfix/render/noise.hpp"
#include "starfix/render/psf.hpp"
#include "starfix/render/rasterizer.hpp"
#include "starfix/starid/crlb.hpp"

namespace starfix::sim {

namespace {

const std::vector<std::string> kSweepNames{"psf_sigma", "snr",       "mag",      "background", "read_noise",
                                           "window",    "threshold", "gradient", "glow_scale"};

// A sloped background (gradient sweeps): a plane along y over the band of star rows about the image's middle row,
// level background_e there; it holds to kRampPx either side (the star windows and the background meshes next to
// them) and is level beyond.
constexpr int kBandPx = 16, kRampPx = 24;

double param(const TunePoint& p, const std::string& name, double fallback) {
  const auto it = p.params.find(name);
  return it == p.params.end() ? fallback : it->second;
}

}  // namespace

Sweep parse_sweep(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos)
    throw std::invalid_argument("--sweep '" + text + "': expected name=a:b:step or name=v1,v2");
  Sweep s;
  s.name = text.substr(0, eq);
  bool known = false;
  std::string names;
  for (const auto& n : kSweepNames) {
    known = known || n == s.name;
    names += (names.empty() ? "" : ", ") + n;
  }
  if (!known)
    throw std::invalid_argument("--sweep '" + text + "': unknown parameter '" + s.name + "' (known: " + names + ")");
  const std::string spec = text.substr(eq + 1);
  auto number = [&](const std::string& t) {
    std::size_t used = 0;
    double v = 0.0;
    try {
      v = std::stod(t, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != t.size() || !std::isfinite(v))
      throw std::invalid_argument("--sweep '" + text + "': '" + t + "' is not a number");
    return v;
  };
  if (spec.find(':') != std::string::npos) {
    std::stringstream ss(spec);
    std::string a, b, c;
    std::getline(ss, a, ':');
    std::getline(ss, b, ':');
    std::getline(ss, c, ':');
    const double lo = number(a), hi = number(b), step = number(c);
    if (!(step > 0.0) || hi < lo) throw std::invalid_argument("--sweep '" + text + "': need a <= b and step > 0");
    for (int k = 0; lo + k * step <= hi + 1e-9 * std::max(1.0, std::abs(hi)); ++k) s.values.push_back(lo + k * step);
  } else {
    std::stringstream ss(spec);
    for (std::string t; std::getline(ss, t, ',');) s.values.push_back(number(t));
  }
  if (s.values.empty()) throw std::invalid_argument("--sweep '" + text + "': no values");
  return s;
}

std::vector<TunePoint> sweep_points(const std::vector<Sweep>& sweeps) {
  std::vector<TunePoint> points(1);
  for (const Sweep& s : sweeps) {
    std::vector<TunePoint> next;
    for (const TunePoint& p : points)
      for (double v : s.values) {
        TunePoint q = p;
        q.params[s.name] = v;
        next.push_back(q);
      }
    points = next;
  }
  return points;
}

std::vector<TuneRow> run_tune_point(const TuneSettings& st, const TunePoint& p, std::size_t point_index) {
  SensorConfig sensor = st.sensor;
  sensor.optics.psf_sigma_px = param(p, "psf_sigma", sensor.optics.psf_sigma_px);
  sensor.detector.read_noise_e = param(p, "read_noise", sensor.detector.read_noise_e);
  const double background_e = param(p, "background", sensor.detector.dark_current_e_s * sensor.detector.exposure_s);
  const double gradient = param(p, "gradient", 0.0);      // e-/px per px along y
  const double glow_scale = param(p, "glow_scale", 0.0);  // px
  if (glow_scale < 0.0 || (glow_scale > 0.0 && gradient != 0.0))
    throw std::invalid_argument("glow_scale " + std::to_string(glow_scale) +
                                ": a positive scale in px, and not with a gradient (the glow has its own slope)");
  const double ramp_e = kRampPx * std::abs(gradient);  // the plane's depth below the middle row's level
  if (ramp_e > background_e) {
    std::ostringstream msg;
    msg << "gradient " << gradient << " e-/px per px: the plane over +-" << kRampPx << " px needs a background of at "
        << "least " << ramp_e << " e- (it is " << background_e << "; sweep background too)";
    throw std::invalid_argument(msg.str());
  }
  // What is added to the dark level at row y (the ramp or the glow, level beyond +-kRampPx of the middle row).
  const int y_mid = sensor.camera.height_px / 2;
  auto added_e = [&](double y) {
    const double d = std::clamp(y - y_mid, -double(kRampPx), double(kRampPx));
    return glow_scale > 0.0 ? background_e * std::exp(-d / glow_scale) : gradient * d + ramp_e;
  };
  // With a glow the whole level is the glow's (the dark current off); with a ramp the dark current is its base.
  sensor.detector.dark_current_e_s = glow_scale > 0.0 ? 0.0 : (background_e - ramp_e) / sensor.detector.exposure_s;
  sensor.detector.cosmic_ray_rate_cm2_s = 0.0;
  const double sigma = sensor.optics.psf_sigma_px;
  const double K = sensor.detector.adc_gain_dn_per_e;

  // The bound for the noise actually in the image: dark and read noise, quantisation (1/12 DN^2), and the
  // DSNU when fixed patterns are on (a calibrated pipeline would remove it).
  starid::CrlbInput crlb;
  crlb.psf_sigma_px = sigma;
  crlb.background_e = background_e;
  const double dsnu2 = st.fixed_patterns ? sensor.detector.dsnu_e * sensor.detector.dsnu_e : 0.0;
  crlb.read_noise_e =
      std::sqrt(sensor.detector.read_noise_e * sensor.detector.read_noise_e + 1.0 / (12.0 * K * K) + dsnu2);
  if (p.params.count("mag"))
    crlb.flux_e = render::electrons_from_vmag(sensor, p.params.at("mag"));
  else
    crlb.flux_e = starid::flux_for_snr(param(p, "snr", 50.0), crlb);
  const double snr = starid::star_snr(crlb);

  const int w = sensor.camera.width_px, h = sensor.camera.height_px;
  const int spacing = std::max(16, static_cast<int>(std::ceil(16.0 * sigma)));
  const int margin = spacing;
  // With a gradient or a glow the stars sit in the rows of the band, where the profile holds.
  const bool sloped = gradient != 0.0 || glow_scale > 0.0;
  const int band = std::min(kBandPx, spacing);
  const int first_row = sloped ? y_mid - band : margin;
  const int per_row = (w - 2 * margin) / spacing + 1;
  const int per_col = sloped ? 3 : (h - 2 * margin) / spacing + 1;
  const int row_step = sloped ? band : spacing;
  const int per_image = per_row * per_col;
  // The bound: each star's own background (the rows of a sloped band differ), RMS over the stars.
  double bound2 = 0.0;
  for (int gy = 0; gy < per_col; ++gy) {
    starid::CrlbInput local = crlb;
    const double row = first_row + gy * row_step;
    local.background_e = glow_scale > 0.0 ? added_e(row) : background_e + gradient * (row - y_mid);  // glow: no dark
    bound2 += std::pow(starid::crlb_x_phase_averaged(local), 2) / per_col;
  }
  const double bound = std::sqrt(bound2);
  const int images = (st.stars + per_image - 1) / per_image;

  const auto raster = render::make_rasterizer(st.rasterizer, w, h, sigma).rasterizer;
  const render::SensorNoise noise(sensor);
  render::NoiseOptions no;
  no.fixed_patterns = st.fixed_patterns;
  no.cosmic_rays = false;

  std::vector<TuneRow> rows(st.algorithms.size());
  std::vector<std::unique_ptr<starid::Centroider>> algos;
  for (std::size_t a = 0; a < st.algorithms.size(); ++a) {
    starid::CentroidOptions co = pipeline::extract_options_for(sensor).centroid;
    co.window_px = static_cast<int>(param(p, "window", 0));
    co.prnu = st.fixed_patterns ? sensor.detector.prnu : 0.0;  // the weights model the noise that is in the image
    co.threshold_sigma = param(p, "threshold", co.threshold_sigma);
    algos.push_back(starid::make_centroider(st.algorithms[a], co));
    TuneRow& r = rows[a];
    r.algorithm = st.algorithms[a];
    r.psf_sigma_px = sigma;
    r.snr = snr;
    r.flux_e = crlb.flux_e;
    r.background_e = background_e;
    r.read_noise_e = sensor.detector.read_noise_e;
    r.window_px = co.window_px;
    r.threshold_sigma = co.threshold_sigma;
    r.gradient_e_px = gradient;
    r.glow_scale_px = glow_scale;
    r.crlb_px = bound;
    r.scurve_bias_px.assign(static_cast<std::size_t>(st.scurve_bins), 0.0);
    r.scurve_n.assign(static_cast<std::size_t>(st.scurve_bins), 0);
  }
  std::vector<double> sum2(rows.size(), 0.0), sum_dx(rows.size(), 0.0), sum_dy(rows.size(), 0.0);
  // Per algorithm and y-phase bin: the y errors' count, sum and sum of squares.
  const auto bins = static_cast<std::size_t>(st.scurve_bins);
  std::vector<std::vector<double>> y_n(rows.size(), std::vector<double>(bins)), y_sum = y_n, y_sum2 = y_n;

  // Saturation: the brightest pixel's expected electrons above what the ADC (or the full well) can record.
  const double max_e = std::min(sensor.detector.full_well_e,
                                (std::ldexp(1.0, sensor.detector.adc_bits) - 1.0 - sensor.detector.adc_offset_dn) / K);
  int saturated = 0;
  int placed = 0;
  for (int im = 0; im < images; ++im) {
    std::mt19937_64 rng(st.seed * 1000003ULL + point_index * 1009ULL + static_cast<std::uint64_t>(im));
    auto u = [&] { return static_cast<double>(rng() >> 11) * 0x1.0p-53 - 0.5; };
    std::vector<render::StarSpot> spots;
    for (int gy = 0; gy < per_col; ++gy)
      for (int gx = 0; gx < per_row && placed < st.stars; ++gx, ++placed)
        spots.push_back({margin + gx * spacing + u(), first_row + gy * row_step + u(), crlb.flux_e});
    for (const auto& sp : spots) {
      const double peak = crlb.flux_e * psf_pixel_fraction(sp.x_px - std::round(sp.x_px), sigma) *
                          psf_pixel_fraction(sp.y_px - std::round(sp.y_px), sigma);
      saturated += peak + background_e > max_e;
    }
    render::ElectronImage e = raster->draw(spots);
    if (sloped)
      for (int y = 0; y < h; ++y) {
        const auto added = static_cast<float>(added_e(y));
        for (int x = 0; x < w; ++x) e.at(x, y) += added;
      }
    const render::DigitalImage dn = noise.apply(e, rng(), no);
    cv::Mat img(h, w, CV_32F);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) img.at<float>(y, x) = dn.at(x, y);
    const starid::BackgroundMap bg = starid::estimate_background(img);
    for (std::size_t a = 0; a < algos.size(); ++a) {
      TuneRow& r = rows[a];
      for (const auto& s : spots) {
        const starid::CentroidResult m =
            algos[a]->measure(img, bg, static_cast<int>(std::lround(s.x_px)), static_cast<int>(std::lround(s.y_px)));
        const double dx = m.x - s.x_px, dy = m.y - s.y_px;
        if (!m.ok || std::hypot(dx, dy) > 2.0) {
          ++r.failures;
          continue;
        }
        sum2[a] += dx * dx + dy * dy;
        sum_dx[a] += dx;
        sum_dy[a] += dy;
        ++r.n_stars;
        r.plane_fraction += m.fitted_plane;
        const double phase = s.x_px - std::round(s.x_px);  // [-0.5, 0.5]
        const int bin = std::clamp(static_cast<int>((phase + 0.5) * st.scurve_bins), 0, st.scurve_bins - 1);
        r.scurve_bias_px[static_cast<std::size_t>(bin)] += dx;
        ++r.scurve_n[static_cast<std::size_t>(bin)];
        const double phase_y = s.y_px - std::round(s.y_px);
        const auto bin_y = static_cast<std::size_t>(
            std::clamp(static_cast<int>((phase_y + 0.5) * st.scurve_bins), 0, st.scurve_bins - 1));
        y_n[a][bin_y] += 1.0;
        y_sum[a][bin_y] += dy;
        y_sum2[a][bin_y] += dy * dy;
      }
    }
  }
  for (std::size_t a = 0; a < rows.size(); ++a) {
    TuneRow& r = rows[a];
    r.saturated_fraction = placed ? static_cast<double>(saturated) / placed : 0.0;
    if (r.n_stars == 0) continue;
    r.rms_error_px = std::sqrt(sum2[a] / (2.0 * r.n_stars));  // per axis
    r.ratio = r.rms_error_px / r.crlb_px;
    r.bias_px = std::hypot(sum_dx[a], sum_dy[a]) / r.n_stars;
    r.bias_y_px = sum_dy[a] / r.n_stars;
    r.plane_fraction /= r.n_stars;
    for (std::size_t b = 0; b < r.scurve_n.size(); ++b)
      if (r.scurve_n[b]) r.scurve_bias_px[b] /= r.scurve_n[b];
    // Each bin's mean squared, less its variance (the sample variance over n): the phase's own part, squared.
    double part2 = 0.0;
    int used = 0;
    for (std::size_t b = 0; b < bins; ++b) {
      const double n = y_n[a][b];
      if (n < 2.0) continue;
      const double mean = y_sum[a][b] / n, var = (y_sum2[a][b] - n * mean * mean) / (n - 1.0);
      part2 += mean * mean - var / n;
      ++used;
    }
    r.phase_bias_y_px = used ? std::sqrt(std::max(0.0, part2 / used)) : 0.0;
  }
  return rows;
}

}  // namespace starfix::sim
