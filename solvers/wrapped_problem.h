#pragma once
// A problem that is another one with something added (a count, a record, a
// memory of evaluations): it answers every question as `inner` does, and a
// subclass overrides only what it adds to.
//
//   class Counted final : public sera::solvers::WrappedProblem {
//    public:
//     using WrappedProblem::WrappedProblem;
//     bool Evaluate(ConstVectorRef x, VectorRef f, VectorRef g) const override {
//       ++calls_;
//       return inner().Evaluate(x, f, g);
//     }
//     mutable int calls_ = 0;
//   };
#include <string>
#include <vector>

#include "sera/solvers/problem.h"

namespace sera::solvers {

class WrappedProblem : public Problem {
 public:
  /// inner is not owned and must outlive this.
  explicit WrappedProblem(const Problem& inner) : inner_(inner) {}

  std::string Name() const override { return inner_.Name(); }
  int NumObjectives() const override { return inner_.NumObjectives(); }
  int NumInequalityConstraints() const override { return inner_.NumInequalityConstraints(); }
  Eigen::VectorXd LowerBounds() const override { return inner_.LowerBounds(); }
  Eigen::VectorXd UpperBounds() const override { return inner_.UpperBounds(); }
  bool Evaluate(ConstVectorRef x, VectorRef f, VectorRef g) const override { return inner_.Evaluate(x, f, g); }
  /// inner's batch, under this problem's stop flag (see PassStopFlag).
  void EvaluateBatch(const Eigen::MatrixXd& x, int num_threads, Eigen::MatrixXd* f, Eigen::MatrixXd* g,
                     std::vector<std::uint8_t>* ok) const override {
    const PassStopFlag pass(*this);
    inner_.EvaluateBatch(x, num_threads, f, g, ok);
  }

 protected:
  const Problem& inner() const { return inner_; }
  /// For the time of a batch, inner polls the stop flag a solver set on this
  /// problem (a solver sets it on the problem it solves, the wrapper).
  class PassStopFlag {
   public:
    explicit PassStopFlag(const WrappedProblem& wrapper) : inner_(wrapper.inner_) {
      inner_.SetStopFlag(wrapper.StopFlag());
    }
    ~PassStopFlag() { inner_.SetStopFlag(nullptr); }
    PassStopFlag(const PassStopFlag&) = delete;
    PassStopFlag& operator=(const PassStopFlag&) = delete;

   private:
    const Problem& inner_;
  };

 private:
  const Problem& inner_;
};

}  // namespace sera::solvers
