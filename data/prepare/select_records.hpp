// `meshlm select-records`: the records of a prepared file within a face-count
// range, into a new file of the same layout. A subset keeps its source's
// split: training meshes picked from a pretraining run's train.h5 and
// held-out ones from its eval.h5 stay unseen by its encoder, which a fresh
// `prepare` with other filters would not promise (its split is reshuffled).
#pragma once

#include <string>

namespace meshlm {

struct RecordFilter {
  long min_faces = 0, max_faces = 0;  // inclusive; max 0: no upper bound
  long limit = 0;                     // keep at most this many (0: all), in file order
};

struct SelectReport {
  long read = 0, kept = 0;
};

// Writes `output` atomically (a failure leaves no partial file); refuses to
// write over `input`.
SelectReport select_records(const std::string& input, const std::string& output, const RecordFilter& filter);

}  // namespace meshlm
