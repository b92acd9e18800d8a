#include "data/prepare/select_records.hpp"

#include <filesystem>

#include "core/error.hpp"
#include "data/dataset.hpp"

namespace meshlm {

SelectReport select_records(const std::string& input, const std::string& output, const RecordFilter& f) {
  namespace fs = std::filesystem;
  MESHLM_CHECK(f.min_faces >= 0 && f.max_faces >= 0 && f.limit >= 0, "select-records: face counts and limit must not be negative");
  MESHLM_CHECK(f.max_faces == 0 || f.max_faces >= f.min_faces,
               "select-records: --max-faces " << f.max_faces << " is below --min-faces " << f.min_faces);
  std::error_code ec;
  MESHLM_CHECK(!fs::exists(output) || !fs::equivalent(input, output, ec), output << ": is the input file; write the subset elsewhere");
  const DatasetReader reader(input);
  reader.verify();
  const fs::path parent = fs::path(output).parent_path();
  if (!parent.empty()) fs::create_directories(parent, ec);
  MESHLM_CHECK(!ec, parent.string() << ": cannot create the output folder: " << ec.message());
  DatasetWriter writer(output, reader.layout());
  SelectReport report;
  for (long i = 0; i < reader.size() && (f.limit == 0 || report.kept < f.limit); ++i) {
    const DatasetRecord r = reader.read(i);
    ++report.read;
    const long faces = static_cast<long>(r.mesh.faces.rows());
    if (faces < f.min_faces || (f.max_faces > 0 && faces > f.max_faces)) continue;
    writer.append(r);
    ++report.kept;
  }
  MESHLM_CHECK(report.kept > 0, input << ": no record has " << f.min_faces << ".."
                                      << (f.max_faces > 0 ? std::to_string(f.max_faces) : std::string("any")) << " faces; "
                                      << output << " is not written");
  writer.close();
  return report;
}

}  // namespace meshlm
