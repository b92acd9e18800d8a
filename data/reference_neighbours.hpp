// A training split's references for model.reference (issue 41): for each
// training uid, its nearest other training meshes by point-cloud Chamfer
// (leave-one-out), found once by `meshlm neighbours` and read by whatever
// trains with references. A tab-separated file beside the dataset:
//   uid <TAB> neighbour uids, ';'-joined, nearest first <TAB> their distances, ';'-joined
#pragma once

#include <string>
#include <vector>

namespace meshlm {

// Where a split's neighbours file lives unless named: beside it, the
// split's name with .neighbours.tsv (TRAIN.h5 -> TRAIN.neighbours.tsv).
std::string neighbours_path_for(const std::string& dataset);

// With loader.reference_fit (`meshlm neighbours --retrieval-fit FIT`):
// each row's neighbours fitted to that row's stored cloud, as a dataset of
// their own (TRAIN.references-FIT.h5) and the table naming them
// (TRAIN.neighbours-FIT.tsv), both beside the split.
std::string fitted_neighbours_path_for(const std::string& dataset, const std::string& fit);
std::string fitted_references_path_for(const std::string& dataset, const std::string& fit);

struct ReferenceNeighbours {
  struct Row {
    std::string uid;
    std::vector<std::string> neighbours;  // nearest first
    std::vector<double> distances;        // Chamfer, both ways, unsquared
  };
  std::vector<Row> rows;

  // Written aside and renamed into place (nothing half-written under `path`).
  void write(const std::string& path) const;
  // Errors name the file and line: a row without three fields, neighbour
  // and distance lists of different lengths, a row that names itself.
  static ReferenceNeighbours read(const std::string& path);
};

}  // namespace meshlm
