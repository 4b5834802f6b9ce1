#include "core/bandit_schedule.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <stdexcept>

#include "core/format.h"

namespace tolgrasp {
namespace {

// SplitMix64's finaliser (Steele, Lea, Flood 2014), as TieKey in core/adaptive_plan.cc.
std::uint64_t Mix(std::uint64_t x) {
  std::uint64_t z = x + 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// Keeps the Thompson draws apart from the tie-breaking draws of the rounds on the same seed.
constexpr std::uint64_t kThompsonSalt = 0x7468'6f6d'7073'6f6eULL;  // "thompson"

// A uniform double in (0, 1) from draw `d` of stream `key`: 53 random bits, centred.
double Uniform(std::uint64_t key, std::uint64_t d) {
  const std::uint64_t bits = Mix(key + d * 0x9e3779b97f4a7c15ULL) >> 11;
  return (static_cast<double>(bits) + 0.5) * 0x1.0p-53;
}

// Gamma(shape, 1) for shape >= 1 (Marsaglia & Tsang 2000), consuming draws from *d on.
// The acceptance rate is above 95%; after 1000 rejections (probability < 1e-1000) it returns
// the mean, so the stream is always finite.
double GammaDraw(double shape, std::uint64_t key, std::uint64_t* d) {
  const double dd = shape - 1.0 / 3.0;
  const double c = 1.0 / std::sqrt(9.0 * dd);
  for (int attempt = 0; attempt < 1000; ++attempt) {
    const double u1 = Uniform(key, (*d)++), u2 = Uniform(key, (*d)++);
    const double x = std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
    double v = 1.0 + c * x;
    if (v <= 0) continue;
    v = v * v * v;
    const double u = Uniform(key, (*d)++);
    if (std::log(u) < 0.5 * x * x + dd - dd * v + dd * std::log(v)) return dd * v;
  }
  return shape;
}

// Bernoulli relative entropy kl(p, q), q in (0, 1).
double Kl(double p, double q) {
  double kl = 0;
  if (p > 0) kl += p * std::log(p / q);
  if (p < 1) kl += (1 - p) * std::log((1 - p) / (1 - q));
  return kl;
}

}  // namespace

const char* ScheduleKindName(ScheduleKind kind) {
  switch (kind) {
    case ScheduleKind::kThompson: return "thompson";
    case ScheduleKind::kLucb: return "lucb";
    case ScheduleKind::kTopTwo: return "top-two";
    case ScheduleKind::kRounds: break;
  }
  return "rounds";
}

const char* BanditBoundName(BanditBound bound) {
  return bound == BanditBound::kFullRun ? "full-run" : "population";
}

const char* BanditExplorationName(BanditExploration exploration) {
  return exploration == BanditExploration::kHeuristic ? "heuristic" : "union";
}

Status ValidateBandit(const BanditOptions& o) {
  if (o.kind == ScheduleKind::kRounds) return Status::Ok();
  if (o.batch < 1) return Status::InvalidArgument("bandit.batch: must be >= 1 candidate, got 0");
  if (o.block < 1) return Status::InvalidArgument("bandit.block: must be >= 1 perturbation, got 0");
  if (o.initial < 1) {
    return Status::InvalidArgument("bandit.initial: must be >= 1 perturbation, got 0");
  }
  if (!std::isfinite(o.delta) || !(o.delta > 0) || !(o.delta < 1)) {
    return Status::InvalidArgument("bandit.delta: must be in (0, 1), got " + FormatDouble(o.delta));
  }
  if (!std::isfinite(o.epsilon) || !(o.epsilon >= 0) || !(o.epsilon < 1)) {
    return Status::InvalidArgument("bandit.epsilon: must be in [0, 1), got " +
                                   FormatDouble(o.epsilon));
  }
  if (!std::isfinite(o.epsilon_relative) || !(o.epsilon_relative >= 0) ||
      !(o.epsilon_relative < 1)) {
    return Status::InvalidArgument("bandit.epsilon_relative: must be in [0, 1), got " +
                                   FormatDouble(o.epsilon_relative));
  }
  return Status::Ok();
}

KlInterval KlConfidenceInterval(std::uint64_t successes, std::uint64_t trials, double beta) {
  KlInterval interval;
  if (trials == 0 || successes > trials) return interval;
  const double t = static_cast<double>(trials);
  const double p = static_cast<double>(successes) / t;
  // kl(p, q) is decreasing in q on [0, p] and increasing on [p, 1]; each bisection keeps the
  // end that violates the bound (or is 0 / 1) and returns it, so the interval only widens.
  if (successes > 0) {
    double lo = 0, hi = p;
    for (int i = 0; i < 64; ++i) {
      const double mid = 0.5 * (lo + hi);
      if (mid <= lo || mid >= hi) break;
      (t * Kl(p, mid) <= beta ? hi : lo) = mid;
    }
    interval.lower = lo;
  }
  if (successes < trials) {
    double lo = p, hi = 1;
    for (int i = 0; i < 64; ++i) {
      const double mid = 0.5 * (lo + hi);
      if (mid <= lo || mid >= hi) break;
      (t * Kl(p, mid) <= beta ? lo : hi) = mid;
    }
    interval.upper = hi;
  }
  return interval;
}

HypergeometricTails HypergeometricTail(std::uint64_t x, std::uint64_t population,
                                       std::uint64_t marked, std::uint64_t draws) {
  HypergeometricTails tails;
  if (marked > population || draws > population) return tails;
  // Support [lo, hi]; the pmf is log-concave, so terms fall monotonically away from the mode.
  const std::uint64_t lo = draws + marked > population ? draws + marked - population : 0;
  const std::uint64_t hi = std::min(draws, marked);
  if (x < lo) return HypergeometricTails{0, 1};
  if (x > hi) return HypergeometricTails{1, 0};
  const double n = static_cast<double>(population), k = static_cast<double>(marked),
               t = static_cast<double>(draws);
  // The mode floor((t + 1)(k + 1) / (n + 2)), clamped to the support.
  std::uint64_t mode = static_cast<std::uint64_t>(std::floor((t + 1) * (k + 1) / (n + 2)));
  mode = std::clamp(mode, lo, hi);
  // pmf(y + 1) / pmf(y) = (k - y)(t - y) / ((y + 1)(n - k - t + y + 1)); terms relative to
  // pmf(mode) = 1, so no term exceeds 1. The tails are ratios of sums of the same terms.
  constexpr double kNegligible = 1e-30;
  double below = 0, above = 0, total = 1;  // sums over y <= x and y >= x of the terms
  if (mode <= x) below += 1;
  if (mode >= x) above += 1;
  double term = 1;
  for (std::uint64_t y = mode; y < hi; ++y) {  // term for y + 1
    const double yy = static_cast<double>(y);
    term *= (k - yy) * (t - yy) / ((yy + 1) * (n - k - t + yy + 1));
    if (term < kNegligible) break;
    total += term;
    if (y + 1 <= x) below += term;
    if (y + 1 >= x) above += term;
  }
  term = 1;
  for (std::uint64_t y = mode; y > lo; --y) {  // term for y - 1
    const double yy = static_cast<double>(y);
    term *= yy * (n - k - t + yy) / ((k - yy + 1) * (t - yy + 1));
    if (term < kNegligible) break;
    total += term;
    if (y - 1 <= x) below += term;
    if (y - 1 >= x) above += term;
  }
  tails.at_most = std::min(1.0, below / total);
  tails.at_least = std::min(1.0, above / total);
  return tails;
}

CountInterval FullRunCountInterval(std::uint64_t successes, std::uint64_t trials,
                                   std::uint64_t population, double alpha_half) {
  if (trials > population || successes > trials) return CountInterval{0, population};
  const std::uint64_t untried = population - trials;
  // S in [s, s + untried]. P(X <= s | S) falls and P(X >= s | S) rises with S (monotone
  // likelihood ratio), so each end is a bisection over integers; an end is kept whenever its
  // tail is > alpha_half, so the interval contains every S the data do not reject.
  CountInterval interval{successes, successes + untried};
  {  // upper: the largest S with P(X <= s | S) > alpha_half (S = s always qualifies: tail 1)
    std::uint64_t ok = successes, bad = successes + untried + 1;
    while (bad - ok > 1) {
      const std::uint64_t mid = ok + (bad - ok) / 2;
      (HypergeometricTail(successes, population, mid, trials).at_most > alpha_half ? ok : bad) =
          mid;
    }
    interval.upper = ok;
  }
  {  // lower: the smallest S with P(X >= s | S) > alpha_half (S = s + untried qualifies)
    std::uint64_t ok = successes + untried, bad = successes;  // bad: exclusive below
    if (HypergeometricTail(successes, population, successes, trials).at_least > alpha_half) {
      ok = successes;
    } else {
      while (ok - bad > 1) {
        const std::uint64_t mid = bad + (ok - bad) / 2;
        (HypergeometricTail(successes, population, mid, trials).at_least > alpha_half ? ok : bad) =
            mid;
      }
    }
    interval.lower = ok;
  }
  return interval;
}

double BetaDraw(double a, double b, std::uint64_t key) {
  std::uint64_t d = 0;
  const double x = GammaDraw(a, key, &d);
  const double y = GammaDraw(b, Mix(key ^ 0x5bd1e995ULL), &d);
  return x / (x + y);
}

BanditSelection::BanditSelection(std::size_t num_candidates, std::uint64_t n,
                                 const BanditOptions& options, std::uint64_t seed)
    : k_(num_candidates), n_(n), options_(options), seed_(seed) {
  if (num_candidates == 0) throw std::invalid_argument("BanditSelection: no candidates");
  if (n == 0) throw std::invalid_argument("BanditSelection: N = 0");
  if (options.kind == ScheduleKind::kRounds) {
    throw std::invalid_argument("BanditSelection: the schedule is rounds");
  }
  if (Status s = ValidateBandit(options); !s.ok()) {
    throw std::invalid_argument("BanditSelection: " + s.message());
  }
  successes_.assign(k_, 0);
  trials_.assign(k_, 0);
  cursors_.assign(k_, 0);
  pulls_.assign(k_, 0);
  lower_.assign(k_, 0.0);
  upper_.assign(k_, 1.0);
  std::vector<std::uint32_t> all(k_);
  std::iota(all.begin(), all.end(), std::uint32_t{0});
  Enqueue(all);  // step 0: the warm-up
}

void BanditSelection::UpdateBounds(std::uint32_t a) {
  // Union: beta = log(2 / alpha), alpha = delta / (K j (j + 1)), in logs (alpha may
  // underflow). Heuristic: beta = log((1 + log t) / delta).
  const double j = static_cast<double>(pulls_[a]);
  const double beta =
      options_.exploration == BanditExploration::kHeuristic
          ? std::log1p(std::log(static_cast<double>(std::max<std::uint64_t>(trials_[a], 1)))) -
                std::log(options_.delta)
          : std::log(2.0) + std::log(static_cast<double>(k_)) + std::log(j) + std::log(j + 1) -
                std::log(options_.delta);
  if (options_.bound == BanditBound::kFullRun) {
    // Each side at alpha / 2 = exp(-beta); the full run's Q is its count over N.
    const CountInterval count =
        FullRunCountInterval(successes_[a], std::min(trials_[a], n_), n_, std::exp(-beta));
    lower_[a] = static_cast<double>(count.lower) / static_cast<double>(n_);
    upper_[a] = static_cast<double>(count.upper) / static_cast<double>(n_);
    return;
  }
  const KlInterval interval = KlConfidenceInterval(successes_[a], trials_[a], beta);
  lower_[a] = interval.lower;
  upper_[a] = interval.upper;
}

bool BanditSelection::LeaderBefore(std::uint32_t a, std::uint32_t b) const {
  if (lower_[a] != lower_[b]) return lower_[a] > lower_[b];
  // Exact Q comparison by cross-multiplication (trials 0 means Q = 0).
  __extension__ typedef unsigned __int128 Uint128;
  const std::uint64_t ta = trials_[a] == 0 ? 1 : trials_[a], tb = trials_[b] == 0 ? 1 : trials_[b];
  const Uint128 left = static_cast<Uint128>(trials_[a] == 0 ? 0 : successes_[a]) * tb;
  const Uint128 right = static_cast<Uint128>(trials_[b] == 0 ? 0 : successes_[b]) * ta;
  if (left != right) return left > right;
  return a < b;
}

std::uint32_t BanditSelection::Leader() const {
  std::uint32_t best = 0;
  for (std::uint32_t a = 1; a < k_; ++a) {
    if (LeaderBefore(a, best)) best = a;
  }
  return best;
}

std::vector<std::uint32_t> BanditSelection::RankOrder() const {
  std::vector<std::uint32_t> order(k_);
  std::iota(order.begin(), order.end(), std::uint32_t{0});
  std::sort(order.begin(), order.end(),
            [&](std::uint32_t a, std::uint32_t b) { return LeaderBefore(a, b); });
  return order;
}

std::size_t BanditSelection::pullable() const {
  return static_cast<std::size_t>(
      std::count_if(cursors_.begin(), cursors_.end(), [&](std::uint64_t c) { return c < n_; }));
}

bool BanditSelection::Settled(std::uint32_t a, std::uint32_t g) const {
  return (1 - options_.epsilon_relative) * upper_[a] - options_.epsilon <= lower_[g];
}

double BanditSelection::Draw(std::uint32_t a, std::uint64_t key) const {
  const double s = static_cast<double>(successes_[a]);
  const double f = static_cast<double>(trials_[a] - successes_[a]);
  const double theta = BetaDraw(1 + s, 1 + f, key);
  if (options_.bound != BanditBound::kFullRun) return theta;
  const double untried = static_cast<double>(n_ - std::min(trials_[a], n_));
  return (s + untried * theta) / static_cast<double>(n_);
}

double BanditSelection::leader_lower() const { return lower_[Leader()]; }

double BanditSelection::challenger_upper() const {
  const std::uint32_t g = Leader();
  double best = 0;
  for (std::uint32_t a = 0; a < k_; ++a) {
    if (a != g) best = std::max(best, upper_[a]);
  }
  return best;
}

std::vector<std::uint32_t> BanditSelection::Choose() const {
  // Open: the candidates that can still change the answer. a != g is open while its cursor
  // is below N and it is not Settled (else, with the bounds holding, it is not more than the
  // tolerance better than g, and more trials of it cannot make the rule hold sooner); g is
  // open while its cursor is below N and some other candidate is not Settled.
  const std::uint32_t g = Leader();
  std::vector<std::uint32_t> open;
  bool ambiguous = false;
  for (std::uint32_t a = 0; a < k_; ++a) {
    if (a == g || Settled(a, g)) continue;
    ambiguous = true;
    if (cursors_[a] < n_) open.push_back(a);
  }
  if (ambiguous && cursors_[g] < n_) {
    open.insert(std::lower_bound(open.begin(), open.end(), g), g);
  }
  if (open.empty()) return open;
  const std::size_t batch = options_.batch;
  const std::uint64_t step_key = Mix(Mix(Mix(seed_ ^ kThompsonSalt) ^ step_));
  if (options_.kind == ScheduleKind::kThompson) {
    std::vector<std::pair<double, std::uint32_t>> draws;
    draws.reserve(open.size());
    for (std::uint32_t a : open) draws.emplace_back(Draw(a, Mix(step_key ^ a)), a);
    const std::size_t take = std::min(batch, draws.size());
    auto larger = [](const std::pair<double, std::uint32_t>& x,
                     const std::pair<double, std::uint32_t>& y) {
      return x.first > y.first || (x.first == y.first && x.second < y.second);
    };
    std::partial_sort(draws.begin(), draws.begin() + static_cast<std::ptrdiff_t>(take),
                      draws.end(), larger);
    std::vector<std::uint32_t> chosen;
    for (std::size_t i = 0; i < take; ++i) chosen.push_back(draws[i].second);
    return chosen;
  }
  if (options_.kind == ScheduleKind::kTopTwo) {
    // Top-two Thompson (Russo 2016; Jourdan et al. 2022 for the stopping rule), batched: slot i
    // draws every open candidate not yet chosen (stream (step, 2i)) and takes the argmax I; on
    // a fair coin of (step, i) it takes instead the argmax J != I of a second draw (stream
    // (step, 2i + 1)), the challenger. Argmax ties go to the smaller index.
    std::vector<std::uint32_t> chosen;
    std::vector<bool> taken(k_, false);
    auto argmax = [&](std::uint64_t stream, std::uint32_t skip) {
      double best = -1;
      std::uint32_t best_a = static_cast<std::uint32_t>(k_);
      const std::uint64_t key = Mix(step_key ^ Mix(stream));
      for (std::uint32_t a : open) {
        if (taken[a] || a == skip) continue;
        const double d = Draw(a, Mix(key ^ a));
        if (d > best) best = d, best_a = a;
      }
      return best_a;
    };
    const std::uint32_t none = static_cast<std::uint32_t>(k_);
    for (std::size_t i = 0; i < std::min(batch, open.size()); ++i) {
      const std::uint32_t leader = argmax(2 * i, none);
      std::uint32_t pick = leader;
      if (Mix(step_key ^ (0xc0ffeeULL + i)) >> 63) {
        const std::uint32_t challenger = argmax(2 * i + 1, leader);
        if (challenger != none) pick = challenger;
      }
      taken[pick] = true;
      chosen.push_back(pick);
    }
    return chosen;
  }
  // LUCB: the leader and the challengers of largest upper bound.
  std::vector<std::uint32_t> chosen;
  if (cursors_[g] < n_) chosen.push_back(g);
  std::vector<std::uint32_t> challengers;
  for (std::uint32_t a : open) {
    if (a != g) challengers.push_back(a);
  }
  const std::size_t take = std::min(batch - chosen.size(), challengers.size());
  std::partial_sort(challengers.begin(), challengers.begin() + static_cast<std::ptrdiff_t>(take),
                    challengers.end(), [&](std::uint32_t a, std::uint32_t b) {
                      return upper_[a] > upper_[b] || (upper_[a] == upper_[b] && a < b);
                    });
  chosen.insert(chosen.end(), challengers.begin(),
                challengers.begin() + static_cast<std::ptrdiff_t>(take));
  return chosen;
}

void BanditSelection::Enqueue(const std::vector<std::uint32_t>& chosen) {
  std::vector<std::uint32_t> order = chosen;
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    return cursors_[a] < cursors_[b] || (cursors_[a] == cursors_[b] && a < b);
  });
  queue_.clear();
  for (std::uint32_t a : order) {
    const std::uint64_t c = cursors_[a];
    if (queue_.empty() || queue_.back().begin != c) {
      BanditUnit unit;
      unit.step = step_;
      unit.begin = c;
      unit.end = c == 0 ? std::min(options_.initial, n_) : std::min(c + options_.block, n_);
      queue_.push_back(std::move(unit));
    }
    queue_.back().active.push_back(a);
  }
  step_chosen_ = static_cast<std::uint32_t>(order.size());
}

void BanditSelection::Complete(const ShardCounts& counts) {
  if (done_) throw std::logic_error("BanditSelection::Complete: the selection is done");
  const BanditUnit unit = queue_.front();
  queue_.erase(queue_.begin());
  for (std::size_t i = 0; i < unit.active.size(); ++i) {
    const std::uint32_t a = unit.active[i];
    successes_[a] += counts.successes[i];
    trials_[a] += counts.evaluated;
    cursors_[a] = unit.end;  // the whole range is consumed, evaluated or not (first-k)
    ++pulls_[a];
    UpdateBounds(a);
  }
  const std::uint64_t m = unit.active.size();
  evaluations_ += counts.evaluated * m;
  valid_evaluations_ += (counts.evaluated - counts.rejected) * m;
  if (unit.end > frontier_) {  // blocks are aligned, so this unit starts at the frontier
    frontier_ = unit.end;
    frontier_evaluated_ += counts.evaluated;
    frontier_rejected_ += counts.rejected;
  }
  if (queue_.empty()) EndStep();
}

void BanditSelection::EndStep() {
  ++steps_done_;
  const std::uint32_t g = Leader();
  points_.push_back(BanditPoint{evaluations_, frontier_, g, step_chosen_});
  bool settled = true;
  for (std::uint32_t a = 0; a < k_ && settled; ++a) {
    if (a != g) settled = Settled(a, g);
  }
  if (settled) {
    stopped_confident_ = true;
    done_ = true;
    return;
  }
  if (options_.max_evaluations > 0 && evaluations_ >= options_.max_evaluations) {
    done_ = true;
    return;
  }
  ++step_;
  const std::vector<std::uint32_t> chosen = Choose();
  if (chosen.empty()) {
    done_ = true;
    return;
  }
  Enqueue(chosen);
}

}  // namespace tolgrasp
