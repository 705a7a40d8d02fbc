#pragma once
// The learning layer draws from sera's one generator, solvers::RandomStream
// (xoshiro256**, exact UniformInt); Rng is its name here.
//
//   learning::Rng rng(learning::StreamSeed(seed, run));   // one per run
//   if (rng.Bernoulli(0.1)) { int a = rng.UniformInt(4); }

#include "sera/solvers/random_stream.h"

namespace sera::learning {

using Rng = solvers::RandomStream;
using solvers::StreamSeed;

}  // namespace sera::learning
