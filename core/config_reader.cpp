#include "core/config_reader.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>

namespace meshlm {
namespace {

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

}  // namespace

namespace {

// Values a config may hold once its aliases are expanded: far above any real
// config, far below what a small file of nested aliases can stand for
// ("billion laughs": nine levels of nine references, 387 million values).
constexpr std::size_t kMaxConfigValues = 100000;

// Counts the values below `node` as reading them would visit them (an alias
// once per reference), giving up at the limit so that time stays bounded.
void check_expanded_size(const YAML::Node& node, std::size_t* left, const std::string& name) {
  MESHLM_CHECK(*left > 0, name << ": the config expands to more than " << kMaxConfigValues
                                << " values (nested aliases?); refused");
  --*left;
  if (node.IsMap()) {
    for (const auto& kv : node) check_expanded_size(kv.second, left, name);
  } else if (node.IsSequence()) {
    for (const auto& item : node) check_expanded_size(item, left, name);
  }
}

YAML::Node parse_mapping(const std::function<YAML::Node()>& load, const std::string& name) {
  try {
    YAML::Node node = load();
    MESHLM_CHECK(!node || node.IsMap(), name << ": a config must be a YAML mapping");
    std::size_t left = kMaxConfigValues;
    check_expanded_size(node, &left, name);
    return node ? node : YAML::Node(YAML::NodeType::Map);
  } catch (const YAML::Exception& e) {
    MESHLM_FAIL(name << ":" << e.mark.line + 1 << ": invalid YAML: " << e.msg);
  }
}

using Origins = std::map<std::string, std::string>;

std::string join_key(const std::string& path, const std::string& key) { return path.empty() ? key : path + "." + key; }

bool is_under(const std::string& candidate, const std::string& path) {
  if (candidate.compare(0, path.size(), path) != 0) return false;
  return candidate.size() == path.size() || candidate[path.size()] == '.' || candidate[path.size()] == '[';
}

void erase_under(Origins* origins, const std::string& path) {
  for (auto it = origins->lower_bound(path); it != origins->end() && it->first.compare(0, path.size(), path) == 0;)
    it = is_under(it->first, path) ? origins->erase(it) : std::next(it);
}

// Every key path below `node` -> `label(mark)`.
void record(const YAML::Node& node, const std::string& path, const std::function<std::string(const YAML::Mark&)>& label,
            Origins* out) {
  if (node.IsMap()) {
    for (const auto& kv : node) {
      const std::string p = join_key(path, kv.first.as<std::string>());
      (*out)[p] = label(kv.first.Mark());
      record(kv.second, p, label, out);
    }
  } else if (node.IsSequence()) {
    for (std::size_t i = 0; i < node.size(); ++i) {
      const std::string p = path + "[" + std::to_string(i) + "]";
      (*out)[p] = label(node[i].Mark());
      record(node[i], p, label, out);
    }
  }
}

struct Loaded {
  YAML::Node node;
  Origins origins;
};

// Later mappings win key by key; nested mappings merge. Origins follow the
// values that win.
void merge_into(YAML::Node base, const YAML::Node& top, const std::string& path, Origins* base_origins,
                const Origins& top_origins) {
  for (const auto& kv : top) {
    const std::string key = kv.first.as<std::string>();
    const std::string p = join_key(path, key);
    YAML::Node existing = base[key];
    if (existing && existing.IsMap() && kv.second.IsMap()) {
      merge_into(existing, kv.second, p, base_origins, top_origins);
      (*base_origins)[p] = top_origins.at(p);
    } else {
      base[key] = YAML::Clone(kv.second);
      erase_under(base_origins, p);
      for (auto it = top_origins.lower_bound(p); it != top_origins.end() && it->first.compare(0, p.size(), p) == 0; ++it)
        if (is_under(it->first, p)) (*base_origins)[it->first] = it->second;
    }
  }
}

// `defaults: [a.yaml, b.yaml]` (paths relative to the file) are read first
// and this file's own keys laid over them.
Loaded load_with_defaults(const std::string& path, int depth) {
  MESHLM_CHECK(depth < 16, path << ": defaults nest too deep (a cycle?)");
  std::ifstream probe(path);
  MESHLM_CHECK(probe.good(), path << ": cannot open config file");
  Loaded own{parse_mapping([&] { return YAML::LoadFile(path); }, path), {}};
  record(own.node, "", [&](const YAML::Mark& m) { return path + ":" + std::to_string(m.line + 1); }, &own.origins);
  if (!own.node["defaults"]) return own;
  MESHLM_CHECK(own.node["defaults"].IsSequence(),
               path << ":" << own.node["defaults"].Mark().line + 1 << ": defaults must be a list of files");
  Loaded merged{YAML::Node(YAML::NodeType::Map), {}};
  for (const auto& d : own.node["defaults"]) {
    const std::string rel = d.as<std::string>();
    const std::string included = (std::filesystem::path(path).parent_path() / rel).string();
    const Loaded inner = load_with_defaults(included, depth + 1);
    merge_into(merged.node, inner.node, "", &merged.origins, inner.origins);
  }
  own.node.remove("defaults");
  erase_under(&own.origins, "defaults");
  merge_into(merged.node, own.node, "", &merged.origins, own.origins);
  return merged;
}

}  // namespace

ConfigReader ConfigReader::from_file(const std::string& path, const std::vector<std::string>& overrides) {
  Loaded root = load_with_defaults(path, 0);
  for (const std::string& o : overrides) {
    const auto eq = o.find('=');
    MESHLM_CHECK(eq != std::string::npos && eq > 0, "override '" << o << "' must look like section.key=value");
    std::vector<std::string> keys;
    std::stringstream path_stream(o.substr(0, eq));
    for (std::string k; std::getline(path_stream, k, '.');) keys.push_back(k);
    YAML::Node value;
    try {
      value = YAML::Load(o.substr(eq + 1));
    } catch (const YAML::Exception& e) {
      MESHLM_FAIL("override '" << o << "': invalid value: " << e.msg);
    }
    // Walk by assignment: yaml-cpp nodes are handles, so this edits root.
    const std::string label = "override " + o;
    std::vector<YAML::Node> chain{root.node};
    std::string p;
    for (std::size_t i = 0; i + 1 < keys.size(); ++i) {
      p = join_key(p, keys[i]);
      YAML::Node next = chain.back()[keys[i]];
      MESHLM_CHECK(!next || next.IsMap(), "override '" << o << "': '" << keys[i] << "' is not a mapping");
      if (!next) {
        chain.back()[keys[i]] = YAML::Node(YAML::NodeType::Map);
        root.origins[p] = label;
      }
      chain.push_back(chain.back()[keys[i]]);
    }
    chain.back()[keys.back()] = value;
    p = join_key(p, keys.back());
    erase_under(&root.origins, p);
    root.origins[p] = label;
    record(value, p, [&](const YAML::Mark&) { return label; }, &root.origins);
  }
  return ConfigReader(root.node, std::make_shared<Shared>(Shared{path, std::move(root.origins)}), "");
}

ConfigReader ConfigReader::from_string(const std::string& text, const std::string& name) {
  return ConfigReader(parse_mapping([&] { return YAML::Load(text); }, name), std::make_shared<Shared>(Shared{name, {}}), "");
}

ConfigReader::ConfigReader(YAML::Node node, std::shared_ptr<Shared> shared, std::string prefix)
    : node_(std::move(node)), shared_(std::move(shared)), prefix_(std::move(prefix)) {}

YAML::Node ConfigReader::lookup(const std::string& key) {
  used_->insert(key);
  return node_[key];
}

bool ConfigReader::has(const std::string& key) const { return static_cast<bool>(node_[key]); }

ConfigReader ConfigReader::child(const std::string& key) {
  YAML::Node value = lookup(key);
  MESHLM_CHECK(!value || value.IsMap(), where(key) << ": expected a mapping of settings");
  ConfigReader c(value ? value : YAML::Node(YAML::NodeType::Map), shared_, prefix_ + key + ".");
  children_->push_back(c);
  return c;
}

std::vector<ConfigReader> ConfigReader::children(const std::string& key) {
  YAML::Node value = lookup(key);
  MESHLM_CHECK(!value || value.IsSequence(), where(key) << ": expected a list of mappings");
  std::vector<ConfigReader> out;
  if (!value) return out;
  for (std::size_t i = 0; i < value.size(); ++i) {
    YAML::Node item = value[i];
    MESHLM_CHECK(item.IsMap(), where(key) << "[" << i << "]: expected a mapping of settings");
    ConfigReader c(item, shared_, prefix_ + key + "[" + std::to_string(i) + "].");
    children_->push_back(c);
    out.push_back(c);
  }
  return out;
}

std::string ConfigReader::origin(const std::string& key) const {
  if (shared_->origins.empty()) {
    const YAML::Node value = node_[key];
    const YAML::Mark mark = value ? value.Mark() : node_.Mark();
    return mark.line >= 0 ? shared_->file + ":" + std::to_string(mark.line + 1) : shared_->file;
  }
  auto it = shared_->origins.find(prefix_ + key);
  if (it == shared_->origins.end() && !prefix_.empty()) it = shared_->origins.find(prefix_.substr(0, prefix_.size() - 1));
  return it != shared_->origins.end() ? it->second : shared_->file;
}

std::string ConfigReader::where(const std::string& key) const { return origin(key) + ": " + prefix_ + key; }

void ConfigReader::collect_unknown(std::vector<std::string>* out) const {
  for (const auto& kv : node_) {
    const std::string key = kv.first.as<std::string>();
    if (used_->count(key)) continue;
    std::string best;
    std::size_t best_distance = 3;
    for (const auto& known : *used_) {
      const std::size_t d = edit_distance(key, known);
      if (d < best_distance) {
        best_distance = d;
        best = known;
      }
    }
    const std::string at = shared_->origins.empty() ? shared_->file + ":" + std::to_string(kv.first.Mark().line + 1) : origin(key);
    std::string msg = at + ": unknown key '" + prefix_ + key + "'";
    if (!best.empty()) msg += " (did you mean '" + prefix_ + best + "'?)";
    out->push_back(msg);
  }
  for (const auto& c : *children_) c.collect_unknown(out);
}

void ConfigReader::collect_asked(std::vector<std::string>* out) const {
  std::set<std::string> mappings;
  for (const auto& c : *children_) mappings.insert(c.prefix_);
  for (const auto& key : *used_)
    if (!mappings.count(prefix_ + key + ".")) out->push_back(prefix_ + key);
  for (const auto& c : *children_) c.collect_asked(out);
}

std::vector<std::string> ConfigReader::asked() const {
  std::vector<std::string> out;
  collect_asked(&out);
  return out;
}

void ConfigReader::finish() const {
  std::vector<std::string> unknown;
  collect_unknown(&unknown);
  if (unknown.empty()) return;
  std::string msg;
  for (const auto& u : unknown) msg += (msg.empty() ? "" : "\n") + u;
  throw Error(msg);
}

}  // namespace meshlm
