// motortune report — profile tracking (issue 13 item 4): with a reference profile (tune --reference
// trapezoid:… or s-curve:…) gains.json's "tracking" holds the tuned controller's tracking error r − θ on
// the nominal model, noise-free, with and without the feedforward; the report plots both and quotes
// their largest values during the move beside the --max-tracking-error limit.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "report_internal.hpp"

namespace motortune::report::detail {
namespace {

/// Largest |e| over samples with t ≤ end [out]; NaN when there is none.
double largest(const std::vector<double>& t, const std::vector<double>& e, double end) {
  double m = kNaN;
  for (std::size_t k = 0; k < t.size() && k < e.size(); ++k)
    if (t[k] <= end + 1e-9 && std::isfinite(e[k])) m = std::isnan(m) ? std::fabs(e[k]) : std::max(m, std::fabs(e[k]));
  return m;
}

}  // namespace

void tracking_section(Html& h, const Inputs& in, const io::Units& u) {
  const io::GainsSections& gs = in.gains_sections;
  if (!gs.tracking) return;
  const io::TrackingSection& tracking = *gs.tracking;
  const std::vector<double>& time = tracking.time;
  const std::vector<double>& with = tracking.error_feedforward;
  const std::vector<double>& without = tracking.error_feedback_only;
  if (time.empty() || with.size() != time.size() || without.size() != time.size()) return;
  const io::ReferenceSection reference = gs.reference.value_or(io::ReferenceSection{"", kNaN, kNaN, kNaN, kNaN, kNaN});
  const std::string ou = escape(u.output), tu = escape(u.time);
  h.h2("tracking", "Profile tracking", "tracking");
  const double duration = reference.duration;
  const double move_end = std::isfinite(duration) ? duration : time.back();
  const double limit = reference.max_tracking_error;
  const std::string kind = reference.kind.empty() ? "profile" : reference.kind;
  const bool tuned_with = tracking.feedforward;
  h.p("Reference: " + escape(kind) + " move of " + num(reference.distance) + " " + ou + " at up to " +
      num(reference.velocity) + " " + ou + "/" + tu + " and " + num(reference.acceleration) + " " + ou + "/" +
      tu + "², " + num(move_end, 4) + " " + tu + " long. Feedforward (<code>tracking</code> in <code>" + escape(in.gains_source) +
      "</code>): kS " + num(tracking.kS, 4) + ", kV " + num(tracking.kV, 4) + ", kA " + num(tracking.kA, 4) + ", kG " +
      num(tracking.kG, 4) + "; " + escape(tracking.convention) + ". The gains were tuned " +
      (tuned_with ? "with" : "without") + " it.");

  // The move and as long again (at least 0.1 s) after it: the settling at the end shows too.
  const double span = std::min(time.back(), move_end + std::max(move_end, 0.1));
  Plot p;
  p.title = "Tracking error r − y during the move, with and without feedforward";
  p.x_label = "time [" + u.time + "]";
  p.y_label = "tracking error [" + u.output + "]";
  Series w{"with feedforward", {}, {}, kTunedColor, false, 2.0};
  Series wo{"feedback only", {}, {}, "#E69F00", true, 1.6};
  for (std::size_t k = 0; k < time.size() && time[k] <= span; ++k) {
    w.x.push_back(time[k]);
    w.y.push_back(with[k]);
    wo.x.push_back(time[k]);
    wo.y.push_back(without[k]);
  }
  p.series = {wo, w};
  p.vlines.push_back({move_end, "end of the move", "#555555"});
  if (std::isfinite(limit)) {
    p.hlines.push_back({limit, "±limit " + num(limit, 3) + " " + u.output, kLimitColor});
    p.hlines.push_back({-limit, "", kLimitColor});
  }
  p.height = 280;
  h.raw(figure(p, "The tuned controller on the identified plant, noise-free, as <code>tune</code> simulated it (gains.json "
                  "<code>tracking.time</code>, <code>error_feedforward</code>, <code>error_feedback_only</code>)."));

  // The file's own figures, beside the same maxima taken from its curves.
  const double with_max = tracking.max_error_feedforward, without_max = tracking.max_error_feedback_only;
  const auto ratio = [](double a, double b) { return b > 0 && std::isfinite(a) ? num(a / b, 3) : std::string("—"); };
  h.raw(table({"", "largest |r − y| during the move [" + ou + "]", "from the curve [" + ou + "]", "limit [" + ou + "]"},
              {{"with feedforward", limit_cell(with_max, exceeds(with_max, limit), 4), num(largest(time, with, move_end), 4),
                std::isfinite(limit) ? num(limit, 4) : "none"},
               {"feedback only", limit_cell(without_max, exceeds(without_max, limit), 4), num(largest(time, without, move_end), 4),
                std::isfinite(limit) ? num(limit, 4) : "none"},
               {"ratio with / without", ratio(with_max, without_max), ratio(largest(time, with, move_end), largest(time, without, move_end)), "—"}}));
}

}  // namespace motortune::report::detail
