#include "plot_layers.hpp"

#include <algorithm>
#include <utility>

namespace steadyfeed::cli {

LayerGallery::LayerGallery(std::size_t budget, std::size_t points, double tolerance)
    : budget_(std::max<std::size_t>(budget, 2)), points_(points), tolerance_(tolerance) {
  kept_.reserve(budget_ + 1);
}

void LayerGallery::start(long index, double z) {
  close_current(false);
  current_.emplace(index, z, points_, tolerance_);
}

void LayerGallery::raise_tolerance(double tol) {
  tolerance_ = std::max(tolerance_, tol);
  if (current_) current_->trace.raise_tolerance(tol);
}

void LayerGallery::close_current(bool last) {
  if (!current_) return;
  current_->trace.finish();
  const long i = current_->index;
  const auto strided = [&](const GalleryLayer& l) { return l.index % stride_ == 0; };
  // Layers reach here in order, so the strided ones kept are the multiples of the stride up to
  // i: one more than the budget doubles the stride, which keeps every other one.
  if (strided(*current_) &&
      static_cast<std::size_t>(std::count_if(kept_.begin(), kept_.end(), strided)) >= budget_) {
    stride_ *= 2;
    const auto dropped = [&](const GalleryLayer& l) { return !strided(l) && l.index != 1; };
    kept_.erase(std::remove_if(kept_.begin(), kept_.end(), dropped), kept_.end());
  }
  if (strided(*current_) || i == 1 || last) kept_.push_back(std::move(*current_));
  current_.reset();
}

void LayerGallery::finish() {
  close_current(true);
}

}  // namespace steadyfeed::cli
