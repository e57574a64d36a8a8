#pragma once
// NumPy arrays that are views of a mesh's std::vectors, without copies. A view keeps its owner
// (the Python object holding the vector) alive, and a vector that is replaced by one of another
// size, or removed, while views of it exist is kept until the last of them goes: no view ever
// reads freed memory. Called with the GIL held.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <algorithm>
#include <memory>
#include <vector>

#include "penumbra/image.h"

namespace penumbra::python {
namespace py = pybind11;

/// An image as (a height x width x channels float32 array, the channels' names): a copy, the
/// image's channels being planes of their own.
py::tuple array_of_image(const Image& image);

/// Counts a new view of the buffer at `data`; release_view undoes it.
void hold_view(const void* data);
void release_view(const void* data);
/// Whether views of the buffer at `data` exist.
bool has_views(const void* data);
/// Keeps `storage` (the buffer at `data`, moved out of its vector) until its last view goes.
void keep_until_views_go(const void* data, std::shared_ptr<void> storage);

/// A view of `values` as an array of `columns` numbers of type Scalar per element (one: a flat
/// array), writable, keeping `owner` alive.
template <class Scalar, class T>
py::array view_of(std::vector<T>& values, size_t columns, py::handle owner) {
  static_assert(sizeof(T) % sizeof(Scalar) == 0, "an element is whole Scalars");
  std::vector<py::ssize_t> shape{py::ssize_t(values.size())};
  std::vector<py::ssize_t> strides{py::ssize_t(sizeof(T))};
  if (columns > 1) {
    shape.push_back(py::ssize_t(columns));
    strides.push_back(py::ssize_t(sizeof(Scalar)));
  }
  if (values.empty()) return py::array_t<Scalar>(shape);  // nothing to share
  struct Base {
    py::object owner;
    const void* data;
  };
  auto* base = new Base{py::reinterpret_borrow<py::object>(owner), values.data()};
  hold_view(base->data);
  py::capsule guard(base, [](void* p) {
    auto* b = static_cast<Base*>(p);
    release_view(b->data);
    delete b;
  });
  return py::array_t<Scalar>(shape, strides, reinterpret_cast<Scalar*>(values.data()), guard);
}

/// Gives `values` up (it is about to be replaced or destroyed): moved aside while views of it
/// exist.
template <class T>
void retire(std::vector<T>& values) {
  if (values.empty() || !has_views(values.data())) return;
  const void* data = values.data();
  keep_until_views_go(data, std::make_shared<std::vector<T>>(std::move(values)));
  values = {};
}

/// Sets `values` to `fresh`: in place when the sizes agree (views see the new numbers), else
/// the old buffer retired.
template <class T>
void replace(std::vector<T>& values, std::vector<T>&& fresh) {
  if (fresh.size() == values.size()) {
    std::copy(fresh.begin(), fresh.end(), values.begin());
    return;
  }
  retire(values);
  values = std::move(fresh);
}

}  // namespace penumbra::python
