#pragma once
/// \file
/// The progress and interruption hook of long computations (`FitOptions::progress`,
/// `CvOptions::progress`).

#include <functional>

namespace dynkern {

/// Called by a long computation on the thread that called it (never from
/// inside an OpenMP parallel region) with (steps done, steps in all) of the
/// stage that is running; done ≤ total. The cross-validation counts folds
/// over its whole grid (`CvOptions::progress`); a fit (`FitOptions::progress`)
/// counts each long stage's own steps — the kernel matrix's row panels, the
/// tiled Cholesky's panels, the Nyström / random-feature row blocks, the
/// sparse + low-rank solver's stages, the parts — so `done` restarts at each
/// stage. Its purpose is feedback and interruption: an exception thrown by
/// the hook stops the computation at that step and propagates unchanged out
/// of `fit_model` / `fit_model_cv` (everything allocated is released, no
/// state is kept: the next call with the same options gives the same bits).
/// An empty function is never called.
using ProgressCallback = std::function<void(int done, int total)>;

}  // namespace dynkern
