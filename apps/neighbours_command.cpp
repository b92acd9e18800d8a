// meshlm neighbours: each training mesh's nearest other training meshes by
// point-cloud Chamfer, leave-one-out: the references model.reference trains
// with (issue 41). Held-out uids can never be among them: a training split
// that holds one is refused before anything is written.
#include <cstdio>

#include "apps/commands.hpp"
#include "apps/retrieval_fit_flags.hpp"
#include "core/error.hpp"
#include "eval/retrieval.hpp"
#include "eval/shown_mesh.hpp"

namespace meshlm::cli {

std::function<int()> add_neighbours_command(CLI::App& app) {
  struct Options {
    std::string data, out, references;
    std::vector<std::string> held_out;
    int k = 3, points = 1024, threads = 0, bins = StretchFitOptions{}.bins;
    std::string fit = "none";
    double fit_scale = StretchFitOptions{}.max_scale;
  };
  auto o = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand("neighbours", "Each training mesh's nearest other training meshes by point-cloud Chamfer");
  sub->add_option("--data", o->data, "the training split (.h5), or with --references the split whose references are found")->required();
  sub->add_option("--references", o->references,
                  "the training split (.h5) the references come from, for another split's rows (validation's references)");
  sub->add_option("--out", o->out, "neighbours file written (default: the split's name with .neighbours.tsv)");
  sub->add_option("--k", o->k, "neighbours per mesh, nearest first")->capture_default_str();
  sub->add_option("--held-out", o->held_out, "held-out splits (.h5) whose uids the training split must not hold");
  sub->add_option("--num-points", o->points, "points of each stored cloud compared")->capture_default_str();
  sub->add_option("--threads", o->threads, "threads (0: all cores)")->capture_default_str();
  add_retrieval_fit_flags(sub, &o->fit, &o->fit_scale);
  sub->add_option("--bins", o->bins, "with --retrieval-fit: the bins a fit is scored at (the model's)")->capture_default_str();
  return [o] {
    MESHLM_CHECK(is_retrieval_fit(o->fit), "--retrieval-fit must be " << kRetrievalFits << ", got '" << o->fit << "'");
    const std::string out = o->out.empty() ? neighbours_path_for(o->data) : o->out;
    const RetrievalOptions options{o->points, 0, o->threads};
    const std::string train = o->references.empty() ? o->data : o->references;
    const RetrievalIndex index(train, options);  // built once: the fit below reads it too
    const ReferenceNeighbours table = o->references.empty()
                                          ? find_reference_neighbours(index, train, o->held_out, o->k)
                                          : find_reference_neighbours(index, train, o->held_out, o->k, o->data);
    table.write(out);
    std::printf("neighbours: %zu meshes of %s, %d each from %s, in %s\n", table.rows.size(), o->data.c_str(), o->k, train.c_str(),
                out.c_str());
    if (o->fit != "none") {
      // Each row's neighbours fitted to that row's own stored cloud (loader.reference_fit).
      const ShowOptions show = show_options(o->fit, o->fit_scale, o->bins, StretchFitOptions{}.seed);
      const std::string refs = fitted_references_path_for(o->data, o->fit), fitted_table = fitted_neighbours_path_for(o->data, o->fit);
      write_fitted_neighbours(table, o->data, index, show, refs, o->threads).write(fitted_table);
      std::printf("neighbours: the same fitted to each mesh's cloud (%s): %s, named in %s\n", o->fit.c_str(), refs.c_str(),
                  fitted_table.c_str());
    }
    return 0;
  };
}

}  // namespace meshlm::cli
