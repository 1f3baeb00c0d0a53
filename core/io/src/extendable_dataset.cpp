#include "extendable_dataset.h"

#include <algorithm>
#include <cerrno>
#include <numeric>

namespace shearcell::io {

ExtendableDataset ExtendableDataset::create(hid_t loc, const std::string& name, hid_t type,
                                            const std::vector<hsize_t>& row_shape,
                                            const ChunkPolicy& chunk, const H5ErrorContext& ctx) {
  ExtendableDataset d;
  d.ctx_ = &ctx;
  d.name_ = name;
  d.row_shape_ = row_shape;
  std::vector<hsize_t> dims{0}, maxdims{H5S_UNLIMITED}, chunks{std::max<hsize_t>(chunk.rows, 1)};
  for (std::size_t k = 0; k < row_shape.size(); ++k) {
    dims.push_back(row_shape[k]);
    maxdims.push_back(row_shape[k]);
    hsize_t c = std::max<hsize_t>(row_shape[k], 1);
    if (k == 0 && chunk.max_row_elems > 0) c = std::min(c, chunk.max_row_elems);
    chunks.push_back(c);
  }
  const int rank = static_cast<int>(dims.size());
  H5Handle space(
      ctx.check(H5Screate_simple(rank, dims.data(), maxdims.data()), "make the space of " + name));
  H5Handle dcpl(ctx.check(H5Pcreate(H5P_DATASET_CREATE), "make dataset properties"));
  ctx.check_status(H5Pset_chunk(dcpl.get(), rank, chunks.data()), "chunk " + name);
  // Every row is written before it is read, so filling chunks first is wasted time.
  H5Pset_fill_time(dcpl.get(), H5D_FILL_TIME_NEVER);
  if (chunk.deflate > 0) {
    ctx.check_status(H5Pset_shuffle(dcpl.get()), "set the shuffle filter on " + name);
    ctx.check_status(H5Pset_deflate(dcpl.get(), static_cast<unsigned>(chunk.deflate)),
                     "set the deflate filter on " + name);
  }
  d.dset_ = H5Handle(ctx.check(
      H5Dcreate2(loc, name.c_str(), type, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
      "create dataset " + name));
  return d;
}

ExtendableDataset ExtendableDataset::open(hid_t loc, const std::string& name,
                                          const H5ErrorContext& ctx) {
  ExtendableDataset d;
  d.ctx_ = &ctx;
  d.name_ = name;
  d.dset_ = H5Handle(ctx.check(H5Dopen2(loc, name.c_str(), H5P_DEFAULT), "open dataset " + name));
  H5Handle space(ctx.check(H5Dget_space(d.dset_.get()), "read the shape of " + name));
  const int rank = H5Sget_simple_extent_ndims(space.get());
  std::vector<hsize_t> dims(static_cast<std::size_t>(std::max(rank, 1)), 0);
  H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  d.rows_ = dims[0];
  d.row_shape_.assign(dims.begin() + 1, dims.end());
  return d;
}

hsize_t ExtendableDataset::row_elements() const {
  return std::accumulate(row_shape_.begin(), row_shape_.end(), hsize_t{1}, std::multiplies<>());
}

ExtendableDataset::RowSelection ExtendableDataset::select_rows(hsize_t first, hsize_t count) const {
  std::vector<hsize_t> start{first}, extent{count};
  for (hsize_t s : row_shape_) {
    start.push_back(0);
    extent.push_back(s);
  }
  H5Handle fspace(ctx_->check(H5Dget_space(dset_.get()), "select rows of " + name_));
  ctx_->check_status(H5Sselect_hyperslab(fspace.get(), H5S_SELECT_SET, start.data(), nullptr,
                                         extent.data(), nullptr),
                     "select rows of " + name_);
  const int rank = static_cast<int>(extent.size());
  H5Handle mspace(ctx_->check(H5Screate_simple(rank, extent.data(), nullptr), "select rows"));
  return {std::move(fspace), std::move(mspace)};
}

void ExtendableDataset::append(const void* data, hsize_t count, hid_t type) {
  if (count == 0) return;
  std::vector<hsize_t> dims{rows_ + count};
  dims.insert(dims.end(), row_shape_.begin(), row_shape_.end());
  errno = 0;
  ctx_->check_status(H5Dset_extent(dset_.get(), dims.data()), "extend " + name_);
  const RowSelection rows = select_rows(rows_, count);
  ctx_->check_status(H5Dwrite(dset_.get(), type, rows.memory_space.get(), rows.file_space.get(),
                              H5P_DEFAULT, data),
                     "write rows of " + name_);
  rows_ += count;
}

void ExtendableDataset::read(hsize_t first, hsize_t count, void* out, hid_t type) const {
  if (count == 0) return;
  const RowSelection rows = select_rows(first, count);
  ctx_->check_status(
      H5Dread(dset_.get(), type, rows.memory_space.get(), rows.file_space.get(), H5P_DEFAULT, out),
      "read rows of " + name_);
}

void ExtendableDataset::truncate(hsize_t rows) {
  if (rows >= rows_) return;
  std::vector<hsize_t> dims{rows};
  dims.insert(dims.end(), row_shape_.begin(), row_shape_.end());
  ctx_->check_status(H5Dset_extent(dset_.get(), dims.data()), "truncate " + name_);
  rows_ = rows;
}

}  // namespace shearcell::io
