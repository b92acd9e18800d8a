#include "data/dataset.hpp"

#include <H5Cpp.h>

#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <vector>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/heap_policy.hpp"

namespace meshlm {
namespace {

// HDF5 (and its C++ wrapper) is built without thread safety here: one lock
// for every call into it.
std::mutex& h5_mutex() {
  static std::mutex m;
  return m;
}

// IEEE half precision, which h5py reads as numpy float16.
H5::FloatType half_type() {
  H5::FloatType t(H5::PredType::IEEE_F32LE);
  t.setFields(15, 10, 5, 0, 10);
  t.setSize(2);
  t.setEbias(15);
  return t;
}

H5::DataSet create_extendible(H5::H5File& file, const std::string& name, const H5::DataType& type,
                              std::vector<hsize_t> row_shape, hsize_t chunk_rows) {
  std::vector<hsize_t> dims{0}, maxdims{H5S_UNLIMITED}, chunk{chunk_rows};
  for (hsize_t d : row_shape) {
    dims.push_back(d);
    maxdims.push_back(d);
    chunk.push_back(d);
  }
  H5::DataSpace space(static_cast<int>(dims.size()), dims.data(), maxdims.data());
  H5::DSetCreatPropList props;
  props.setChunk(static_cast<int>(chunk.size()), chunk.data());
  props.setDeflate(4);
  return file.createDataSet(name, type, space, props);
}

void append_rows(H5::DataSet& ds, const H5::DataType& mem_type, const void* data, hsize_t rows) {
  if (rows == 0) return;
  H5::DataSpace space = ds.getSpace();
  std::vector<hsize_t> dims(space.getSimpleExtentNdims());
  space.getSimpleExtentDims(dims.data());
  std::vector<hsize_t> start(dims.size(), 0), count = dims;
  start[0] = dims[0];
  count[0] = rows;
  dims[0] += rows;
  ds.extend(dims.data());
  H5::DataSpace file_space = ds.getSpace();
  file_space.selectHyperslab(H5S_SELECT_SET, count.data(), start.data());
  H5::DataSpace mem_space(static_cast<int>(count.size()), count.data());
  ds.write(data, mem_type, mem_space, file_space);
}

void read_rows(const H5::DataSet& ds, const H5::DataType& mem_type, void* data, hsize_t first, hsize_t rows) {
  H5::DataSpace file_space = ds.getSpace();
  std::vector<hsize_t> dims(file_space.getSimpleExtentNdims());
  file_space.getSimpleExtentDims(dims.data());
  MESHLM_CHECK(first + rows <= dims[0], "dataset rows [" << first << ", " << first + rows << ") outside " << dims[0]);
  std::vector<hsize_t> start(dims.size(), 0), count = dims;
  start[0] = first;
  count[0] = rows;
  file_space.selectHyperslab(H5S_SELECT_SET, count.data(), start.data());
  H5::DataSpace mem_space(static_cast<int>(count.size()), count.data());
  ds.read(data, mem_type, mem_space, file_space);
}

const char* kColumns[] = {"uid", "source", "vertex_offset", "face_offset", "vertices", "faces", "points",
                          "num_vertices", "num_faces", "sdf_chamfer", "duplicates"};
const char* kOccupancyColumns[] = {"occupancy_points", "occupancy_labels"};

using HalfRows = Eigen::Matrix<Eigen::half, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

template <typename T>
void write_scalar(H5::H5File& file, const char* name, const H5::PredType& file_type, const H5::PredType& mem_type, T value) {
  file.createAttribute(name, file_type, H5::DataSpace(H5S_SCALAR)).write(mem_type, &value);
}

template <typename T>
T read_scalar(const H5::H5File& file, const std::string& path, const char* name, const H5::PredType& mem_type) {
  MESHLM_CHECK(file.attrExists(name), path << ": attribute '" << name << "' is missing");
  T value{};
  file.openAttribute(name).read(mem_type, &value);
  return value;
}

}  // namespace

struct DatasetWriter::Impl {
  std::string path, tmp;
  DatasetLayout layout;
  int points = 0, queries = 0;
  long count = 0;
  std::int64_t vertex_total = 0, face_total = 0;
  std::unique_ptr<H5::H5File> file;  // made in the constructor (H5File cannot be reassigned cleanly)
  H5::StrType str{H5::PredType::C_S1, H5T_VARIABLE};
  std::map<std::string, H5::DataSet> ds;
  bool closed = false;
};

DatasetWriter::DatasetWriter(const std::string& path, const DatasetLayout& layout) : impl_(new Impl) {
  keep_freed_memory_in_heap();  // zlib's state per chunk stays in the heap (core/heap_policy.hpp)
  MESHLM_CHECK(layout.sampling.points > 0, path << ": points per mesh must be positive");
  std::lock_guard<std::mutex> lock(h5_mutex());
  impl_->path = path;
  impl_->tmp = temporary_path_for(path).string();
  impl_->layout = layout;
  impl_->points = layout.sampling.points;
  impl_->queries = layout.occupancy_per_mesh();
  const int points_per_mesh = impl_->points;
  try {
    H5::Exception::dontPrint();
    impl_->file = std::make_unique<H5::H5File>(impl_->tmp, H5F_ACC_TRUNC);
    auto& f = *impl_->file;
    auto& ds = impl_->ds;
    ds["uid"] = create_extendible(f, "uid", impl_->str, {}, 1024);
    ds["source"] = create_extendible(f, "source", impl_->str, {}, 1024);
    ds["vertex_offset"] = create_extendible(f, "vertex_offset", H5::PredType::STD_I64LE, {}, 4096);
    ds["face_offset"] = create_extendible(f, "face_offset", H5::PredType::STD_I64LE, {}, 4096);
    ds["vertices"] = create_extendible(f, "vertices", H5::PredType::IEEE_F32LE, {3}, 16384);
    ds["faces"] = create_extendible(f, "faces", H5::PredType::STD_I32LE, {3}, 16384);
    ds["points"] = create_extendible(f, "points", half_type(), {static_cast<hsize_t>(points_per_mesh), 6}, 1);
    ds["num_vertices"] = create_extendible(f, "num_vertices", H5::PredType::STD_I32LE, {}, 4096);
    ds["num_faces"] = create_extendible(f, "num_faces", H5::PredType::STD_I32LE, {}, 4096);
    ds["sdf_chamfer"] = create_extendible(f, "sdf_chamfer", H5::PredType::IEEE_F32LE, {}, 4096);
    ds["duplicates"] = create_extendible(f, "duplicates", H5::PredType::STD_I32LE, {}, 4096);
    if (impl_->queries > 0) {
      const auto q = static_cast<hsize_t>(impl_->queries);
      ds["occupancy_points"] = create_extendible(f, "occupancy_points", half_type(), {q, 3}, 1);
      ds["occupancy_labels"] = create_extendible(f, "occupancy_labels", H5::PredType::STD_U8LE, {q}, 1);
    }
    const std::int64_t zero = 0;
    append_rows(ds["vertex_offset"], H5::PredType::NATIVE_INT64, &zero, 1);
    append_rows(ds["face_offset"], H5::PredType::NATIVE_INT64, &zero, 1);
  } catch (const H5::Exception& e) {
    MESHLM_FAIL(path << ": cannot create dataset file: " << e.getDetailMsg() << free_space_note(path));
  }
}

DatasetWriter::~DatasetWriter() {
  if (!impl_->closed) {
    std::lock_guard<std::mutex> lock(h5_mutex());
    try {
      impl_->ds.clear();
      if (impl_->file) impl_->file->close();
    } catch (...) {
    }
    std::error_code ec;
    std::filesystem::remove(impl_->tmp, ec);
  }
}

long DatasetWriter::size() const { return impl_->count; }

void DatasetWriter::append(const DatasetRecord& r) {
  MESHLM_CHECK(r.points.rows() == impl_->points, r.uid << ": " << r.points.rows() << " points, the dataset stores "
                                                       << impl_->points);
  const auto q = static_cast<Eigen::Index>(impl_->queries);
  MESHLM_CHECK(r.occupancy.points.rows() == q && static_cast<Eigen::Index>(r.occupancy.labels.size()) == q,
               r.uid << ": " << r.occupancy.points.rows() << " occupancy queries, the dataset stores " << q);
  // Rounded to half here (Eigen's round-to-nearest-even), not by HDF5's
  // conversion, so that what is stored is exactly round_to_half's values.
  const HalfRows points_half = r.points.cast<Eigen::half>();
  const HalfRows queries_half = r.occupancy.points.cast<Eigen::half>();
  std::lock_guard<std::mutex> lock(h5_mutex());
  auto& ds = impl_->ds;
  try {
    const char* uid = r.uid.c_str();
    const char* source = r.source.c_str();
    append_rows(ds["uid"], impl_->str, &uid, 1);
    append_rows(ds["source"], impl_->str, &source, 1);
    const Eigen::Matrix<float, Eigen::Dynamic, 3, Eigen::RowMajor> v = r.mesh.vertices.cast<float>();
    append_rows(ds["vertices"], H5::PredType::NATIVE_FLOAT, v.data(), static_cast<hsize_t>(v.rows()));
    append_rows(ds["faces"], H5::PredType::NATIVE_INT, r.mesh.faces.data(), static_cast<hsize_t>(r.mesh.faces.rows()));
    append_rows(ds["points"], half_type(), points_half.data(), 1);
    if (q > 0) {
      append_rows(ds["occupancy_points"], half_type(), queries_half.data(), 1);
      append_rows(ds["occupancy_labels"], H5::PredType::NATIVE_UINT8, r.occupancy.labels.data(), 1);
    }
    impl_->vertex_total += r.mesh.vertices.rows();
    impl_->face_total += r.mesh.faces.rows();
    append_rows(ds["vertex_offset"], H5::PredType::NATIVE_INT64, &impl_->vertex_total, 1);
    append_rows(ds["face_offset"], H5::PredType::NATIVE_INT64, &impl_->face_total, 1);
    const int nv = static_cast<int>(r.mesh.vertices.rows()), nf = static_cast<int>(r.mesh.faces.rows());
    append_rows(ds["num_vertices"], H5::PredType::NATIVE_INT, &nv, 1);
    append_rows(ds["num_faces"], H5::PredType::NATIVE_INT, &nf, 1);
    append_rows(ds["sdf_chamfer"], H5::PredType::NATIVE_FLOAT, &r.sdf_chamfer, 1);
    append_rows(ds["duplicates"], H5::PredType::NATIVE_INT, &r.duplicates, 1);
  } catch (const H5::Exception& e) {
    MESHLM_FAIL(impl_->path << ": cannot append " << r.uid << ": " << e.getDetailMsg() << free_space_note(impl_->path));
  }
  ++impl_->count;
}

void DatasetWriter::close() {
  {
    std::lock_guard<std::mutex> lock(h5_mutex());
    try {
      H5::H5File& f = *impl_->file;
      const DatasetLayout& l = impl_->layout;
      const auto& I32 = H5::PredType::STD_I32LE;
      const auto& F64 = H5::PredType::IEEE_F64LE;
      write_scalar(f, "meshlm_schema", I32, H5::PredType::NATIVE_INT, kDatasetSchema);
      write_scalar(f, "points_per_mesh", I32, H5::PredType::NATIVE_INT, impl_->points);
      write_scalar(f, "occupancy_per_mesh", I32, H5::PredType::NATIVE_INT, impl_->queries);
      write_scalar(f, "surface_resolution", I32, H5::PredType::NATIVE_INT, l.sampling.resolution);
      write_scalar(f, "sampling_seed", H5::PredType::STD_U64LE, H5::PredType::NATIVE_UINT64, l.sampling.seed);
      write_scalar(f, "occupancy_uniform", I32, H5::PredType::NATIVE_INT, l.occupancy.uniform);
      write_scalar(f, "occupancy_near", I32, H5::PredType::NATIVE_INT, l.occupancy.near);
      write_scalar(f, "occupancy_near_sigma", F64, H5::PredType::NATIVE_DOUBLE, l.occupancy.near_sigma);
      write_scalar(f, "occupancy_box", F64, H5::PredType::NATIVE_DOUBLE, l.occupancy.box);
      write_scalar(f, "occupancy_resolution", I32, H5::PredType::NATIVE_INT, l.occupancy.resolution);
      H5::StrType str(H5::PredType::C_S1, H5T_VARIABLE);
      f.createAttribute("points_source", str, H5::DataSpace(H5S_SCALAR)).write(str, l.sampling.source);
      impl_->ds.clear();
      impl_->file->close();
    } catch (const H5::Exception& e) {
      MESHLM_FAIL(impl_->path << ": cannot finish dataset file: " << e.getDetailMsg() << free_space_note(impl_->path));
    }
  }
  move_into_place(impl_->tmp, impl_->path);
  impl_->closed = true;
}

struct DatasetReader::Impl {
  std::string path;
  H5::H5File file;
  long count = 0;
  int points = 0, queries = 0;
  DatasetLayout layout;
  std::vector<std::int64_t> vertex_offset, face_offset;
};

DatasetReader::DatasetReader(const std::string& path) : impl_(new Impl) {
  impl_->path = path;
  MESHLM_CHECK(std::filesystem::exists(path), path << ": no such dataset file");
  std::lock_guard<std::mutex> lock(h5_mutex());
  try {
    H5::Exception::dontPrint();
    impl_->file.openFile(path, H5F_ACC_RDONLY);
    MESHLM_CHECK(impl_->file.attrExists("meshlm_schema"), path << ": not a meshlm dataset (no meshlm_schema attribute)");
    int schema = 0;
    impl_->file.openAttribute("meshlm_schema").read(H5::PredType::NATIVE_INT, &schema);
    MESHLM_CHECK(schema == kDatasetSchema,
                 path << ": dataset schema version " << schema << ", this meshlm reads version " << kDatasetSchema
                      << (schema < kDatasetSchema ? " (version 2 added occupancy samples and the sampling settings)" : "")
                      << ": prepare it again with `meshlm prepare --input MESHES --output FOLDER` (the demo's: `make demo`)");
    const H5::H5File& f = impl_->file;
    DatasetLayout& l = impl_->layout;
    impl_->points = read_scalar<int>(f, path, "points_per_mesh", H5::PredType::NATIVE_INT);
    impl_->queries = read_scalar<int>(f, path, "occupancy_per_mesh", H5::PredType::NATIVE_INT);
    l.sampling.points = impl_->points;
    l.sampling.resolution = read_scalar<int>(f, path, "surface_resolution", H5::PredType::NATIVE_INT);
    l.sampling.seed = read_scalar<std::uint64_t>(f, path, "sampling_seed", H5::PredType::NATIVE_UINT64);
    l.occupancy.uniform = read_scalar<int>(f, path, "occupancy_uniform", H5::PredType::NATIVE_INT);
    l.occupancy.near = read_scalar<int>(f, path, "occupancy_near", H5::PredType::NATIVE_INT);
    l.occupancy.near_sigma = read_scalar<double>(f, path, "occupancy_near_sigma", H5::PredType::NATIVE_DOUBLE);
    l.occupancy.box = read_scalar<double>(f, path, "occupancy_box", H5::PredType::NATIVE_DOUBLE);
    if (f.attrExists("occupancy_resolution"))  // added within version 2: 0 (the surface's grid) when absent
      l.occupancy.resolution = read_scalar<int>(f, path, "occupancy_resolution", H5::PredType::NATIVE_INT);
    l.has_occupancy = impl_->queries > 0;
    MESHLM_CHECK(!l.has_occupancy || impl_->queries == l.occupancy.count(),
                 path << ": occupancy_per_mesh " << impl_->queries << " is not occupancy_uniform + occupancy_near");
    MESHLM_CHECK(f.attrExists("points_source"), path << ": attribute 'points_source' is missing");
    H5::StrType str(H5::PredType::C_S1, H5T_VARIABLE);
    f.openAttribute("points_source").read(str, l.sampling.source);
    for (const char* c : kColumns) MESHLM_CHECK(impl_->file.nameExists(c), path << ": column '" << c << "' is missing");
    if (l.has_occupancy)
      for (const char* c : kOccupancyColumns) MESHLM_CHECK(impl_->file.nameExists(c), path << ": column '" << c << "' is missing");
    H5::DataSet vo = impl_->file.openDataSet("vertex_offset"), fo = impl_->file.openDataSet("face_offset");
    hsize_t n = 0;
    vo.getSpace().getSimpleExtentDims(&n);
    MESHLM_CHECK(n >= 1, path << ": empty vertex_offset");
    impl_->count = static_cast<long>(n) - 1;
    impl_->vertex_offset.resize(n);
    impl_->face_offset.resize(n);
    vo.read(impl_->vertex_offset.data(), H5::PredType::NATIVE_INT64);
    fo.read(impl_->face_offset.data(), H5::PredType::NATIVE_INT64);
  } catch (const H5::Exception& e) {
    MESHLM_FAIL(path << ": not a readable HDF5 dataset: " << e.getDetailMsg());
  }
}

DatasetReader::~DatasetReader() = default;
long DatasetReader::size() const { return impl_->count; }
int DatasetReader::points_per_mesh() const { return impl_->points; }
const DatasetLayout& DatasetReader::layout() const { return impl_->layout; }

bool DatasetLayout::operator==(const DatasetLayout& o) const {
  return sampling.source == o.sampling.source && sampling.resolution == o.sampling.resolution &&
         sampling.points == o.sampling.points && sampling.seed == o.sampling.seed && has_occupancy == o.has_occupancy &&
         (!has_occupancy || (occupancy.uniform == o.occupancy.uniform && occupancy.near == o.occupancy.near &&
                             occupancy.near_sigma == o.occupancy.near_sigma && occupancy.box == o.occupancy.box &&
                             occupancy.resolution == o.occupancy.resolution));
}
const std::string& DatasetReader::path() const { return impl_->path; }

DatasetRecord DatasetReader::read(long i) const {
  MESHLM_CHECK(i >= 0 && i < impl_->count, impl_->path << ": record " << i << " outside [0, " << impl_->count << ")");
  std::lock_guard<std::mutex> lock(h5_mutex());
  DatasetRecord r;
  // The column being read, for the message when a chunk fails its checksum
  // or does not inflate (a flipped bit, a damaged copy).
  const char* column = "uid";
  try {
    H5::StrType str(H5::PredType::C_S1, H5T_VARIABLE);
    char* text = nullptr;
    read_rows(impl_->file.openDataSet("uid"), str, &text, i, 1);
    r.uid = text ? text : "";
    std::free(text);
    text = nullptr;
    column = "source";
    read_rows(impl_->file.openDataSet("source"), str, &text, i, 1);
    r.source = text ? text : "";
    std::free(text);
    const hsize_t v0 = impl_->vertex_offset[i], v1 = impl_->vertex_offset[i + 1];
    const hsize_t f0 = impl_->face_offset[i], f1 = impl_->face_offset[i + 1];
    MESHLM_CHECK(v0 <= v1 && f0 <= f1, impl_->path << ": bad offsets at record " << i);
    Eigen::Matrix<float, Eigen::Dynamic, 3, Eigen::RowMajor> v(v1 - v0, 3);
    column = "vertices";
    read_rows(impl_->file.openDataSet("vertices"), H5::PredType::NATIVE_FLOAT, v.data(), v0, v1 - v0);
    r.mesh.vertices = v.cast<double>();
    r.mesh.faces.resize(static_cast<Eigen::Index>(f1 - f0), 3);
    column = "faces";
    read_rows(impl_->file.openDataSet("faces"), H5::PredType::NATIVE_INT, r.mesh.faces.data(), f0, f1 - f0);
    MESHLM_CHECK(r.mesh.faces.size() == 0 || (r.mesh.faces.minCoeff() >= 0 && r.mesh.faces.maxCoeff() < r.mesh.vertices.rows()),
                 impl_->path << ": record " << i << " (" << r.uid << ") has face indices outside its vertices");
    r.points.resize(impl_->points, 6);
    column = "points";
    read_rows(impl_->file.openDataSet("points"), H5::PredType::NATIVE_FLOAT, r.points.data(), i, 1);
    column = "sdf_chamfer";
    read_rows(impl_->file.openDataSet("sdf_chamfer"), H5::PredType::NATIVE_FLOAT, &r.sdf_chamfer, i, 1);
    column = "duplicates";
    read_rows(impl_->file.openDataSet("duplicates"), H5::PredType::NATIVE_INT, &r.duplicates, i, 1);
    if (impl_->queries > 0) {
      r.occupancy.points.resize(impl_->queries, 3);
      r.occupancy.labels.resize(static_cast<std::size_t>(impl_->queries));
      column = "occupancy_points";
      read_rows(impl_->file.openDataSet("occupancy_points"), H5::PredType::NATIVE_FLOAT, r.occupancy.points.data(), i, 1);
      column = "occupancy_labels";
      read_rows(impl_->file.openDataSet("occupancy_labels"), H5::PredType::NATIVE_UINT8, r.occupancy.labels.data(), i, 1);
    }
  } catch (const H5::Exception& e) {
    MESHLM_FAIL(impl_->path << ": cannot read record " << i << (r.uid.empty() ? "" : " (" + r.uid + ")") << ", column '" << column
                            << "': " << e.getDetailMsg() << " (the file is damaged: prepare it again or restore a copy)");
  }
  return r;
}

void DatasetReader::verify() const {
  const long n = impl_->count;
  for (long i = 0; i < n; ++i)
    MESHLM_CHECK(impl_->vertex_offset[i] <= impl_->vertex_offset[i + 1] && impl_->face_offset[i] <= impl_->face_offset[i + 1],
                 impl_->path << ": offsets descend at record " << i);
  const std::map<std::string, hsize_t> rows = {
      {"uid", n},           {"source", n},      {"points", n},
      {"num_vertices", n},  {"num_faces", n},   {"sdf_chamfer", n},
      {"duplicates", n},    {"vertices", static_cast<hsize_t>(impl_->vertex_offset[n])},
      {"faces", static_cast<hsize_t>(impl_->face_offset[n])}};
  std::map<std::string, hsize_t> all = rows;
  if (impl_->queries > 0) all.insert({{"occupancy_points", n}, {"occupancy_labels", n}});
  {
    std::lock_guard<std::mutex> lock(h5_mutex());
    try {
      for (const auto& [column, want] : all) {
        H5::DataSpace space = impl_->file.openDataSet(column).getSpace();
        std::vector<hsize_t> dims(static_cast<std::size_t>(space.getSimpleExtentNdims()));
        space.getSimpleExtentDims(dims.data());
        MESHLM_CHECK(!dims.empty() && dims[0] == want, impl_->path << ": column '" << column << "' has "
                                                                   << (dims.empty() ? 0 : dims[0]) << " rows, the offsets say "
                                                                   << want);
      }
    } catch (const H5::Exception& e) {
      MESHLM_FAIL(impl_->path << ": not a readable HDF5 dataset: " << e.getDetailMsg());
    }
  }
  if (n > 0) {
    read(0);
    read(n - 1);
  }
}

}  // namespace meshlm
