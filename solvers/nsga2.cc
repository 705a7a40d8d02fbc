#include "sera/solvers/nsga2.h"

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "sera/solvers/checksum.h"
#include "sera/solvers/dominance.h"
#include "sera/solvers/indicators.h"
#include "sera/solvers/random_stream.h"
#include "sera/solvers/variation.h"
#include "sera/solvers/thread_count.h"

namespace sera::solvers {
namespace {

static_assert(std::endian::native == std::endian::little,
              "the checkpoint format stores little-endian values");

constexpr double kInfinity = std::numeric_limits<double>::infinity();
constexpr char kMagic[16] = {'S', 'E', 'R', 'A', '-', 'N', 'S', 'G',
                             'A', '2', '-', 'S', 'T', 'A', 'T', 'E'};
constexpr std::uint32_t kFormatVersion = 2;  // 2: violating_evaluations
// Substream of generation t's selection stream; offspring pairs use 0, 1, ...
constexpr std::uint64_t kSelectionSubstream = ~0ULL;

template <typename T>
bool InRange(T value, T low, T high) {
  return value >= low && value <= high;  // false for NaN
}

std::string RangeMessage(const char* field, const std::string& range, double value) {
  std::ostringstream out;
  out << field << ": expected " << range << ", got " << value;
  return out.str();
}

class ByteWriter {
 public:
  template <typename T>
  void Put(T value) {
    char buffer[sizeof(T)];
    std::memcpy(buffer, &value, sizeof(T));
    bytes_.append(buffer, sizeof(T));
  }
  void PutString(const std::string& s) {
    Put<std::uint64_t>(s.size());
    bytes_.append(s);
  }
  void PutMatrix(const Eigen::MatrixXd& m) {
    Put<std::int64_t>(m.rows());
    Put<std::int64_t>(m.cols());
    bytes_.append(reinterpret_cast<const char*>(m.data()), sizeof(double) * m.size());
  }
  void PutVector(const Eigen::VectorXd& v) {
    Put<std::int64_t>(v.size());
    bytes_.append(reinterpret_cast<const char*>(v.data()), sizeof(double) * v.size());
  }
  std::string& bytes() { return bytes_; }

 private:
  std::string bytes_;
};

class ByteReader {
 public:
  explicit ByteReader(std::string_view bytes) : bytes_(bytes) {}
  template <typename T>
  T Get() {
    Need(sizeof(T));
    T value;
    std::memcpy(&value, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return value;
  }
  std::string GetString() {
    const auto size = Get<std::uint64_t>();
    Need(size);
    std::string s(bytes_.substr(pos_, size));
    pos_ += size;
    return s;
  }
  Eigen::MatrixXd GetMatrix() {
    const auto rows = Get<std::int64_t>();
    const auto cols = Get<std::int64_t>();
    if (rows < 0 || cols < 0 || (rows > 0 && cols > (1LL << 40) / rows)) Fail("matrix size");
    // Check the bytes are there before allocating (a corrupt size must not
    // ask for terabytes); no memcpy from/to the null data() of an empty one.
    Need(sizeof(double) * static_cast<std::size_t>(rows * cols));
    Eigen::MatrixXd m(rows, cols);
    if (m.size() > 0) std::memcpy(m.data(), bytes_.data() + pos_, sizeof(double) * m.size());
    pos_ += sizeof(double) * m.size();
    return m;
  }
  Eigen::VectorXd GetVector() {
    const auto size = Get<std::int64_t>();
    if (size < 0 || size > (1LL << 40)) Fail("vector size");
    Need(sizeof(double) * static_cast<std::size_t>(size));
    Eigen::VectorXd v(size);
    if (v.size() > 0) std::memcpy(v.data(), bytes_.data() + pos_, sizeof(double) * v.size());
    pos_ += sizeof(double) * v.size();
    return v;
  }
  bool AtEnd() const { return pos_ == bytes_.size(); }
  [[noreturn]] void Fail(const char* what) const {
    throw std::runtime_error(std::string("NSGA-II state: corrupt ") + what);
  }

 private:
  void Need(std::size_t count) const {
    if (bytes_.size() - pos_ < count) throw std::runtime_error("NSGA-II state: truncated");
  }
  std::string_view bytes_;
  std::size_t pos_ = 0;
};

void PutHistory(ByteWriter* w, const IterationSummary& h) {
  w->Put<std::int32_t>(h.iteration);
  w->Put<std::int64_t>(h.evaluations);
  w->Put<std::int64_t>(h.failed_evaluations);
  w->Put<double>(h.wall_time_s);
  w->Put<std::int32_t>(h.feasible_count);
  w->Put<std::int32_t>(h.front_size);
  w->Put<double>(h.hypervolume);
  w->Put<double>(h.best_objective);
  w->Put<double>(h.min_constraint_violation);
}

IterationSummary GetHistory(ByteReader* r) {
  IterationSummary h;
  h.iteration = r->Get<std::int32_t>();
  h.evaluations = r->Get<std::int64_t>();
  h.failed_evaluations = r->Get<std::int64_t>();
  h.wall_time_s = r->Get<double>();
  h.feasible_count = r->Get<std::int32_t>();
  h.front_size = r->Get<std::int32_t>();
  h.hypervolume = r->Get<double>();
  h.best_objective = r->Get<double>();
  h.min_constraint_violation = r->Get<double>();
  return h;
}

// Evaluates the columns of x and stores them as individuals: failed points
// get +inf objectives so that they can never look good.
void EvaluateInto(const Problem& problem, const Eigen::MatrixXd& x, int num_threads,
                  Eigen::MatrixXd* f, Eigen::MatrixXd* g, std::vector<std::uint8_t>* ok,
                  std::int64_t* failed, std::vector<std::int64_t>* violating) {
  problem.EvaluateBatch(x, num_threads, f, g, ok);
  const int m = problem.NumObjectives();
  const int p = problem.NumInequalityConstraints();
  if (f->rows() != m || f->cols() != x.cols() || g->rows() != p || g->cols() != x.cols() ||
      ok->size() != static_cast<std::size_t>(x.cols())) {
    throw std::logic_error("problem '" + problem.Name() +
                           "': EvaluateBatch returned results of the wrong size");
  }
  for (Eigen::Index k = 0; k < x.cols(); ++k) {
    if (!(*ok)[k] || !f->col(k).allFinite() || !g->col(k).allFinite()) {
      (*ok)[k] = 0;
      f->col(k).setConstant(kInfinity);
      ++*failed;
      continue;
    }
    for (int j = 0; j < p; ++j) (*violating)[j] += (*g)(j, k) > 0.0 ? 1 : 0;
  }
}

Eigen::VectorXd Violations(const Eigen::MatrixXd& g, const std::vector<std::uint8_t>& ok) {
  Eigen::VectorXd v(static_cast<Eigen::Index>(ok.size()));
  for (Eigen::Index k = 0; k < v.size(); ++k) v[k] = ok[k] ? ConstraintViolation(g.col(k)) : kInfinity;
  return v;
}

IterationSummary Record(const Nsga2State& s) {
  IterationSummary h;
  h.iteration = s.generation;
  h.evaluations = s.evaluations;
  h.failed_evaluations = s.failed_evaluations;
  h.wall_time_s = s.elapsed_wall_time_s;
  std::vector<int> front;
  for (int i = 0; i < s.population_size; ++i) {
    const bool feasible = s.constraint_violation[i] == 0.0;
    h.feasible_count += feasible ? 1 : 0;
    if (s.rank[i] == 0) ++h.front_size;
    if (feasible && s.rank[i] == 0) front.push_back(i);
    if (feasible && (std::isnan(h.best_objective) || s.f(0, i) < h.best_objective)) {
      h.best_objective = s.f(0, i);
    }
  }
  h.min_constraint_violation = s.constraint_violation.minCoeff();
  if (s.hypervolume_reference.size() > 0) {
    Eigen::MatrixXd points(s.num_objectives, static_cast<Eigen::Index>(front.size()));
    for (std::size_t k = 0; k < front.size(); ++k) points.col(k) = s.f.col(front[k]);
    h.hypervolume = Hypervolume(points, s.hypervolume_reference);
  }
  return h;
}

// The final first front: feasible when any is, unique in x, sorted by f then x.
std::vector<Solution> FirstFront(const Nsga2State& s) {
  std::vector<int> members;
  for (int i = 0; i < s.population_size; ++i) {
    if (s.rank[i] == 0) members.push_back(i);
  }
  auto lex = [&](int a, int b) {
    for (Eigen::Index r = 0; r < s.f.rows(); ++r) {
      if (s.f(r, a) != s.f(r, b)) return s.f(r, a) < s.f(r, b);
    }
    for (Eigen::Index r = 0; r < s.x.rows(); ++r) {
      if (s.x(r, a) != s.x(r, b)) return s.x(r, a) < s.x(r, b);
    }
    return a < b;
  };
  std::sort(members.begin(), members.end(), lex);
  std::vector<Solution> front;
  for (std::size_t k = 0; k < members.size(); ++k) {
    const int i = members[k];
    if (k > 0 && s.x.col(i) == s.x.col(members[k - 1])) continue;
    Solution solution;
    solution.x = s.x.col(i);
    solution.f = s.f.col(i);
    solution.g = s.g.col(i);
    solution.constraint_violation = s.constraint_violation[i];
    solution.evaluated_ok = s.ok[i] != 0;
    front.push_back(std::move(solution));
  }
  return front;
}

void CheckStoredPopulation(const Nsga2State& s, std::ostream& out) {
  // A checksum proves the file is as written, not that its values are sane:
  // a crafted image would otherwise put gains outside the bounds, or a NaN
  // objective, on the final front.
  for (int i = 0; i < s.x.cols(); ++i) {
    for (int j = 0; j < s.x.rows(); ++j) {
      const double v = s.x(j, i);
      if (!(v >= s.lower_bounds[j] && v <= s.upper_bounds[j])) {
        out << "resume: the checkpoint's individual " << i << " has variable " << j << " = " << v
            << ", outside its bounds [" << s.lower_bounds[j] << ", " << s.upper_bounds[j] << "]";
        return;
      }
    }
    if (!s.ok[i]) continue;  // a failed evaluation is stored as +inf: marked, not a value
    for (int k = 0; k < s.f.rows(); ++k)
      if (!std::isfinite(s.f(k, i))) {
        out << "resume: the checkpoint's individual " << i << " has objective " << k << " = " << s.f(k, i)
            << " although its evaluation succeeded (expected a finite value)";
        return;
      }
    for (int k = 0; k < s.g.rows(); ++k)
      if (std::isnan(s.g(k, i))) {
        out << "resume: the checkpoint's individual " << i << " has constraint " << k << " = nan";
        return;
      }
  }
}

}  // namespace

// ------------------------------------------------------------ options

bool Nsga2Options::IsValid(std::string* why) const {
  std::string message;
  if (!InRange(population_size, 4, 1000000)) {
    message = RangeMessage("population_size", "an integer in [4, 1000000]", population_size);
  } else if (!InRange(generations, 0, 10000000)) {
    message = RangeMessage("generations", "an integer in [0, 10000000]", generations);
  } else if (!InRange(crossover_probability, 0.0, 1.0)) {
    message = RangeMessage("crossover_probability", "a number in [0, 1]", crossover_probability);
  } else if (!InRange(mutation_probability, 0.0, 1.0)) {
    message = RangeMessage("mutation_probability", "a number in [0, 1]", mutation_probability);
  } else if (!InRange(crossover_eta, 0.0, 1000.0)) {
    message = RangeMessage("crossover_eta", "a number in [0, 1000]", crossover_eta);
  } else if (!InRange(mutation_eta, 0.0, 1000.0)) {
    message = RangeMessage("mutation_eta", "a number in [0, 1000]", mutation_eta);
  } else if (!ValidThreadCount(num_threads)) {
    message = RangeMessage("num_threads", "an integer in [0, " + std::to_string(kMaxThreads) + "] (0: all cores)",
                           num_threads);
  } else if (!hypervolume_reference.allFinite()) {
    message = "hypervolume_reference: expected finite values";
  } else {
    for (const Nsga2Observer* observer : observers) {
      if (observer == nullptr) message = "observers: expected no null entries";
    }
  }
  if (message.empty()) return true;
  if (why != nullptr) *why = message;
  return false;
}

bool Nsga2::ValidateOptions(const Problem& problem, std::string* why) const {
  if (!options_.IsValid(why)) return false;
  std::ostringstream out;
  const Eigen::VectorXd lower = problem.LowerBounds();
  const Eigen::VectorXd upper = problem.UpperBounds();
  const int m = problem.NumObjectives();
  if (!lower.allFinite() || !upper.allFinite()) {
    out << "problem '" << problem.Name() << "': NSGA-II needs finite bounds on every variable";
  } else if (options_.hypervolume_reference.size() != 0 && options_.hypervolume_reference.size() != m) {
    out << "hypervolume_reference: expected dim " << m << " (one per objective), got dim "
        << options_.hypervolume_reference.size();
  } else if (options_.initial_population.cols() > 0 &&
             (options_.initial_population.rows() != lower.size() || !options_.initial_population.allFinite() ||
              options_.initial_population.cols() > options_.population_size)) {
    out << "initial_population: expected at most " << options_.population_size << " finite columns of dim "
        << lower.size() << ", got " << options_.initial_population.rows() << " x " << options_.initial_population.cols();
  } else if (const Nsga2State* s = options_.resume_from; s != nullptr) {
    auto mismatch = [&out](const char* field, auto in_state, auto now) {
      out << "resume: the checkpoint was written with " << field << " " << in_state
          << ", this run has " << now;
    };
    const int n = static_cast<int>(lower.size());
    if (s->problem_name != problem.Name()) mismatch("problem", s->problem_name, problem.Name());
    else if (s->num_variables != n) mismatch("num_variables", s->num_variables, n);
    else if (s->num_objectives != m) mismatch("num_objectives", s->num_objectives, m);
    else if (s->num_constraints != problem.NumInequalityConstraints())
      mismatch("num_constraints", s->num_constraints, problem.NumInequalityConstraints());
    else if (s->lower_bounds != lower || s->upper_bounds != upper)
      out << "resume: the checkpoint was written with other variable bounds";
    else if (s->population_size != options_.population_size)
      mismatch("population_size", s->population_size, options_.population_size);
    else if (s->crossover_probability != options_.crossover_probability)
      mismatch("crossover_probability", s->crossover_probability, options_.crossover_probability);
    else if (s->mutation_probability != options_.mutation_probability)
      mismatch("mutation_probability", s->mutation_probability, options_.mutation_probability);
    else if (s->crossover_eta != options_.crossover_eta)
      mismatch("crossover_eta", s->crossover_eta, options_.crossover_eta);
    else if (s->mutation_eta != options_.mutation_eta)
      mismatch("mutation_eta", s->mutation_eta, options_.mutation_eta);
    else if (s->seed != options_.seed) mismatch("seed", s->seed, options_.seed);
    else if (s->hypervolume_reference.size() != options_.hypervolume_reference.size() ||
             s->hypervolume_reference != options_.hypervolume_reference)
      out << "resume: the checkpoint was written with another hypervolume reference point";
    else if (s->generation > options_.generations)
      mismatch("generation", s->generation, std::string("a limit of ") + std::to_string(options_.generations) + " generations");
    else if (s->x.rows() != n || s->x.cols() != s->population_size || s->f.rows() != m ||
             s->f.cols() != s->population_size || s->g.rows() != s->num_constraints ||
             s->g.cols() != s->population_size ||
             s->ok.size() != static_cast<std::size_t>(s->population_size) ||
             s->violating_evaluations.size() != static_cast<std::size_t>(s->num_constraints) ||
             s->history.size() != static_cast<std::size_t>(s->generation) + 1)
      out << "resume: the checkpoint's population has inconsistent sizes";
    else
      CheckStoredPopulation(*s, out);
  }
  const std::string message = out.str();
  if (message.empty()) return true;
  if (why != nullptr) *why = message;
  return false;
}

// ------------------------------------------------------------ state

void Nsga2State::UpdateRanking() {
  constraint_violation = Violations(g, ok);
  const NonDominatedSorting sorting = NonDominatedSort(f, constraint_violation);
  rank = sorting.rank;
  crowding = Eigen::VectorXd::Zero(f.cols());
  for (const std::vector<int>& front : sorting.fronts) {
    const Eigen::VectorXd distance = CrowdingDistance(f, front);
    for (std::size_t k = 0; k < front.size(); ++k) crowding[front[k]] = distance[k];
  }
}

std::string Nsga2State::Serialize() const {
  ByteWriter w;
  w.bytes().append(kMagic, sizeof(kMagic));
  w.Put<std::uint32_t>(kFormatVersion);
  w.PutString(problem_name);
  w.Put<std::int32_t>(num_variables);
  w.Put<std::int32_t>(num_objectives);
  w.Put<std::int32_t>(num_constraints);
  w.PutVector(lower_bounds);
  w.PutVector(upper_bounds);
  w.Put<std::int32_t>(population_size);
  w.Put<double>(crossover_probability);
  w.Put<double>(mutation_probability);
  w.Put<double>(crossover_eta);
  w.Put<double>(mutation_eta);
  w.Put<std::uint64_t>(seed);
  w.PutVector(hypervolume_reference);
  w.Put<std::int32_t>(generation);
  w.Put<std::int32_t>(target_generations);
  w.Put<std::int64_t>(evaluations);
  w.Put<std::int64_t>(failed_evaluations);
  w.Put<std::uint64_t>(violating_evaluations.size());
  for (std::int64_t v : violating_evaluations) w.Put<std::int64_t>(v);
  w.Put<double>(elapsed_wall_time_s);
  w.PutMatrix(x);
  w.PutMatrix(f);
  w.PutMatrix(g);
  w.Put<std::uint64_t>(ok.size());
  w.bytes().append(reinterpret_cast<const char*>(ok.data()), ok.size());
  w.Put<std::uint64_t>(history.size());
  for (const IterationSummary& h : history) PutHistory(&w, h);
  const std::uint64_t checksum = Fnv1a64(w.bytes());
  w.Put<std::uint64_t>(checksum);
  return std::move(w.bytes());
}

Nsga2State Nsga2State::Deserialize(std::string_view bytes) {
  if (bytes.size() < sizeof(kMagic) + sizeof(std::uint32_t) + sizeof(std::uint64_t) ||
      std::memcmp(bytes.data(), kMagic, sizeof(kMagic)) != 0) {
    throw std::runtime_error("NSGA-II state: not a sera NSGA-II checkpoint");
  }
  const std::string_view body = bytes.substr(0, bytes.size() - sizeof(std::uint64_t));
  std::uint64_t stored = 0;
  std::memcpy(&stored, bytes.data() + body.size(), sizeof(stored));
  if (Fnv1a64(body) != stored) throw std::runtime_error("NSGA-II state: checksum mismatch (corrupt file)");
  ByteReader r(body.substr(sizeof(kMagic)));
  const auto version = r.Get<std::uint32_t>();
  if (version != kFormatVersion) {
    throw std::runtime_error("NSGA-II state: format version " + std::to_string(version) +
                             ", this build reads version " + std::to_string(kFormatVersion));
  }
  Nsga2State s;
  s.problem_name = r.GetString();
  s.num_variables = r.Get<std::int32_t>();
  s.num_objectives = r.Get<std::int32_t>();
  s.num_constraints = r.Get<std::int32_t>();
  s.lower_bounds = r.GetVector();
  s.upper_bounds = r.GetVector();
  s.population_size = r.Get<std::int32_t>();
  s.crossover_probability = r.Get<double>();
  s.mutation_probability = r.Get<double>();
  s.crossover_eta = r.Get<double>();
  s.mutation_eta = r.Get<double>();
  s.seed = r.Get<std::uint64_t>();
  s.hypervolume_reference = r.GetVector();
  s.generation = r.Get<std::int32_t>();
  s.target_generations = r.Get<std::int32_t>();
  s.evaluations = r.Get<std::int64_t>();
  s.failed_evaluations = r.Get<std::int64_t>();
  const auto constraints = r.Get<std::uint64_t>();
  if (constraints > 100000ULL) r.Fail("constraint count");
  s.violating_evaluations.resize(constraints);
  for (auto& v : s.violating_evaluations) v = r.Get<std::int64_t>();
  s.elapsed_wall_time_s = r.Get<double>();
  s.x = r.GetMatrix();
  s.f = r.GetMatrix();
  s.g = r.GetMatrix();
  const auto count = r.Get<std::uint64_t>();
  if (count != static_cast<std::uint64_t>(s.x.cols())) r.Fail("population size");
  s.ok.resize(count);
  for (auto& flag : s.ok) flag = r.Get<std::uint8_t>();
  const auto records = r.Get<std::uint64_t>();
  if (records > 100000000ULL) r.Fail("history size");
  for (std::uint64_t k = 0; k < records; ++k) s.history.push_back(GetHistory(&r));
  if (!r.AtEnd()) r.Fail("trailing bytes");
  if (s.population_size < 1 || s.x.cols() != s.population_size || s.f.cols() != s.population_size ||
      s.g.cols() != s.population_size || s.x.rows() != s.num_variables ||
      s.f.rows() != s.num_objectives || s.g.rows() != s.num_constraints ||
      s.violating_evaluations.size() != static_cast<std::size_t>(s.num_constraints)) {
    r.Fail("population sizes");
  }
  s.UpdateRanking();
  return s;
}

// ------------------------------------------------------------ the algorithm

void Nsga2::DoSolve(const Problem& problem, Summary* summary) {
  const auto start = std::chrono::steady_clock::now();
  // The stop flag reaches the problem's batches too (cleared on every exit).
  struct StopFlagScope {
    const Problem& problem;
    ~StopFlagScope() { problem.SetStopFlag(nullptr); }
  } stop_flag_scope{problem};
  problem.SetStopFlag(options_.stop_requested);
  const int n = problem.NumVariables();
  const int m = problem.NumObjectives();
  const int p = problem.NumInequalityConstraints();
  const int size = options_.population_size;
  const Eigen::VectorXd lower = problem.LowerBounds();
  const Eigen::VectorXd upper = problem.UpperBounds();
  double previous_wall_time = 0.0;
  auto now = [&] {
    return previous_wall_time +
           std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };

  Nsga2State state;
  // Where this session's wall time goes: evaluating, and the observers
  // (progress, checkpoints); the rest is selection, sorting and variation.
  double evaluating_s = 0.0, observing_s = 0.0;
  auto timed = [](double& total, auto&& work) {
    struct Lap {  // adds the time on every exit, an interrupted evaluation's too
      double& total;
      std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
      ~Lap() { total += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); }
    } lap{total};
    work();
  };
  // Returns true when an observer or the stop flag asks to stop.
  auto finish_generation = [&]() {
    state.elapsed_wall_time_s = now();
    state.history.push_back(Record(state));
    bool stop = false;
    timed(observing_s, [&] {
      for (Nsga2Observer* observer : options_.observers) {
        if (observer->OnGeneration(state) == ObserverAction::kStop) stop = true;
      }
    });
    if (options_.stop_requested != nullptr && options_.stop_requested->load()) stop = true;
    return stop;
  };

  bool stopped = false;
  if (options_.resume_from != nullptr) {
    state = *options_.resume_from;
    state.UpdateRanking();
    previous_wall_time = state.elapsed_wall_time_s;
  } else {
    state.problem_name = problem.Name();
    state.num_variables = n;
    state.num_objectives = m;
    state.num_constraints = p;
    state.lower_bounds = lower;
    state.upper_bounds = upper;
    state.population_size = size;
    state.crossover_probability = options_.crossover_probability;
    state.mutation_probability = options_.mutation_probability;
    state.crossover_eta = options_.crossover_eta;
    state.mutation_eta = options_.mutation_eta;
    state.seed = options_.seed;
    state.hypervolume_reference = options_.hypervolume_reference;
    state.x.resize(n, size);
    for (int i = 0; i < size; ++i) {
      RandomStream rng(options_.seed, 0, static_cast<std::uint64_t>(i));
      for (int j = 0; j < n; ++j) state.x(j, i) = lower[j] + (upper[j] - lower[j]) * rng.Uniform01();
    }
    const Eigen::MatrixXd& warm = options_.initial_population;
    for (int i = 0; i < std::min<int>(size, static_cast<int>(warm.cols())); ++i)
      state.x.col(i) = warm.col(i).cwiseMax(lower).cwiseMin(upper);
    state.violating_evaluations.assign(problem.NumInequalityConstraints(), 0);
    try {
      timed(evaluating_s, [&] {
        EvaluateInto(problem, state.x, options_.num_threads, &state.f, &state.g, &state.ok,
                     &state.failed_evaluations, &state.violating_evaluations);
      });
    } catch (const EvaluationStopped&) {
      summary->termination = TerminationType::kUserRequested;
      summary->message = "stopped on request during generation 0, before any result";
      summary->evaluation_wall_time_s = evaluating_s;
      return;
    }
    state.evaluations = size;
    state.generation = 0;
    state.UpdateRanking();
    state.target_generations = options_.generations;
    stopped = finish_generation();
  }
  state.target_generations = options_.generations;

  Eigen::MatrixXd offspring(n, size);
  Eigen::MatrixXd offspring_f;
  Eigen::MatrixXd offspring_g;
  std::vector<std::uint8_t> offspring_ok;
  const int pairs = (size + 1) / 2;
  while (!stopped && state.generation < options_.generations) {
    const int t = state.generation + 1;
    // Mating selection as in Deb's reference code: the contestants are the
    // population in random order, twice over (so every individual enters
    // exactly two tournaments when N is even), taken two by two; a binary
    // tournament uses the crowded-comparison operator (lower rank, then larger
    // crowding distance) and a fair coin on a tie. One stream per generation
    // draws the orders and coins; one stream per offspring pair drives its
    // crossover and mutation, so no draw depends on the thread count.
    RandomStream selection_rng(options_.seed, static_cast<std::uint64_t>(t), kSelectionSubstream);
    std::vector<int> contestants;
    contestants.reserve(4 * pairs + size);
    std::vector<int> order(size);
    while (static_cast<int>(contestants.size()) < 4 * pairs) {
      std::iota(order.begin(), order.end(), 0);
      for (int i = size - 1; i > 0; --i) {
        std::swap(order[i], order[selection_rng.UniformInt(static_cast<std::uint64_t>(i) + 1)]);
      }
      contestants.insert(contestants.end(), order.begin(), order.end());
    }
    auto tournament = [&](int a, int b) {
      if (state.rank[a] != state.rank[b]) return state.rank[a] < state.rank[b] ? a : b;
      if (state.crowding[a] != state.crowding[b]) return state.crowding[a] > state.crowding[b] ? a : b;
      return selection_rng.Uniform01() < 0.5 ? a : b;
    };
    std::vector<int> parents(2 * pairs);
    for (int j = 0; j < 2 * pairs; ++j) parents[j] = tournament(contestants[2 * j], contestants[2 * j + 1]);
    Eigen::VectorXd child1(n);
    Eigen::VectorXd child2(n);
    for (int k = 0; k < pairs; ++k) {
      RandomStream rng(options_.seed, static_cast<std::uint64_t>(t), static_cast<std::uint64_t>(k));
      SbxCrossover(state.x.col(parents[2 * k]), state.x.col(parents[2 * k + 1]), lower, upper,
                   options_.crossover_probability, options_.crossover_eta, &rng, child1, child2);
      PolynomialMutation(lower, upper, options_.mutation_probability, options_.mutation_eta, &rng,
                         child1);
      PolynomialMutation(lower, upper, options_.mutation_probability, options_.mutation_eta, &rng,
                         child2);
      offspring.col(2 * k) = child1;
      if (2 * k + 1 < size) offspring.col(2 * k + 1) = child2;
    }
    std::int64_t failed = 0;
    std::vector<std::int64_t> violating = state.violating_evaluations;
    try {
      timed(evaluating_s, [&] {
        EvaluateInto(problem, offspring, options_.num_threads, &offspring_f, &offspring_g, &offspring_ok, &failed,
                     &violating);
      });
    } catch (const EvaluationStopped&) {
      stopped = true;  // this generation's offspring are incomplete: the state stays at generation t - 1
      break;
    }
    state.violating_evaluations = violating;

    // (mu + lambda) survival over parents (columns 0..N-1) and offspring.
    Eigen::MatrixXd all_x(n, 2 * size);
    Eigen::MatrixXd all_f(m, 2 * size);
    Eigen::MatrixXd all_g(p, 2 * size);
    all_x.leftCols(size) = state.x;
    all_x.rightCols(size) = offspring;
    all_f.leftCols(size) = state.f;
    all_f.rightCols(size) = offspring_f;
    all_g.leftCols(size) = state.g;
    all_g.rightCols(size) = offspring_g;
    std::vector<std::uint8_t> all_ok = state.ok;
    all_ok.insert(all_ok.end(), offspring_ok.begin(), offspring_ok.end());
    const NonDominatedSorting sorting = NonDominatedSort(all_f, Violations(all_g, all_ok));
    std::vector<int> chosen;
    chosen.reserve(size);
    for (const std::vector<int>& front : sorting.fronts) {
      const int room = size - static_cast<int>(chosen.size());
      if (room <= 0) break;
      if (static_cast<int>(front.size()) <= room) {
        chosen.insert(chosen.end(), front.begin(), front.end());
        continue;
      }
      const Eigen::VectorXd distance = CrowdingDistance(all_f, front);
      std::vector<int> order(front.size());
      std::iota(order.begin(), order.end(), 0);
      std::sort(order.begin(), order.end(), [&](int a, int b) {
        return distance[a] > distance[b] || (distance[a] == distance[b] && front[a] < front[b]);
      });
      for (int k = 0; k < room; ++k) chosen.push_back(front[order[k]]);
    }
    for (int i = 0; i < size; ++i) {
      state.x.col(i) = all_x.col(chosen[i]);
      state.f.col(i) = all_f.col(chosen[i]);
      state.g.col(i) = all_g.col(chosen[i]);
      state.ok[i] = all_ok[chosen[i]];
    }
    state.generation = t;
    state.evaluations += size;
    state.failed_evaluations += failed;
    state.UpdateRanking();
    stopped = finish_generation();
  }

  summary->solutions = FirstFront(state);
  summary->evaluations = state.evaluations;
  summary->failed_evaluations = state.failed_evaluations;
  summary->violating_evaluations = state.violating_evaluations;
  summary->iterations = state.generation;
  summary->history = state.history;
  summary->evaluation_wall_time_s = evaluating_s;
  summary->observer_wall_time_s = observing_s;
  if (stopped && state.generation < options_.generations) {
    summary->termination = TerminationType::kUserRequested;
    summary->message = "stopped on request after generation " + std::to_string(state.generation) +
                       " of " + std::to_string(options_.generations);
  } else {
    summary->termination = TerminationType::kMaxIterations;
    summary->message = "completed " + std::to_string(state.generation) + " generations";
  }
}

}  // namespace sera::solvers
