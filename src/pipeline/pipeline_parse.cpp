// Pipeline files to a validated DAG: JSON -> stage objects -> overrides -> parameters -> inputs
// -> order -> port types. Every problem is collected; nothing runs unless there are none.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "cloudforge/pipeline/pipeline.hpp"
#include "pipeline/json_text.hpp"

namespace cloudforge::pipeline {
namespace {

using detail::clipped;
using detail::shown;
using nlohmann::json;

std::string join_lines(const std::vector<std::string>& lines) {
  std::string s;
  for (const auto& l : lines) s += (s.empty() ? "" : "\n") + l;
  return s;
}

struct Problems {
  std::string source;
  std::vector<Problem> list;
  std::size_t from_flags = 0;  // problems located in a command-line override
  // Paths and messages can quote user text of any length: keep each problem one short line.
  Problem& add(const std::string& where, const std::string& message) {
    Problem p;
    p.source = source;
    p.where = clipped(where, 160);
    p.message = clipped(message, 400);
    return add(std::move(p));
  }
  Problem& add(Problem p) {
    if (p.from_override()) ++from_flags;
    return list.emplace_back(std::move(p));
  }
  bool any() const { return !list.empty(); }
};

std::string did_you_mean(const std::string& name, const std::vector<std::string>& candidates) {
  const std::string near = nearest_name(name, candidates);
  return near.empty() ? "" : " (did you mean '" + near + "'?)";
}

// Replaces ${name} in every string of `v`; unknown names are reported.
void substitute(json& v, const std::map<std::string, std::string>& vars, const std::string& path,
                Problems& problems) {
  if (v.is_string()) {
    std::string s = v.get<std::string>();
    std::size_t at = 0;
    while ((at = s.find("${", at)) != std::string::npos) {
      const std::size_t end = s.find('}', at);
      if (end == std::string::npos) break;
      const std::string name = s.substr(at + 2, end - at - 2);
      auto it = vars.find(name);
      if (it == vars.end()) {
        problems.add(path, "unknown variable ${" + clipped(name) + "} (set it with --var " +
                               clipped(name) + "=VALUE)");
        return;
      }
      s.replace(at, end - at + 1, it->second);
      at += it->second.size();
    }
    v = s;
  } else if (v.is_array()) {
    for (std::size_t i = 0; i < v.size(); ++i)
      substitute(v[i], vars, path + "[" + std::to_string(i) + "]", problems);
  } else if (v.is_object()) {
    for (auto& [k, e] : v.items()) substitute(e, vars, path + "." + k, problems);
  }
}

struct Draft {
  std::string path;
  json object;
  const StageDefinition* def = nullptr;
  bool inferred = false;  // the type came from the filename's extension (follows --input/--output)
  std::map<std::string, std::string> origin;  // param -> "--set ..." when overridden
  std::map<std::string, std::string> given;   // param -> the override's text
};

const std::set<std::string> kReserved = {"type", "tag", "inputs"};

class Parser {
 public:
  Parser(const StageRegistry& r, const PipelineOverrides& o, Problems& p)
      : registry_(r), overrides_(o), problems_(p) {}

  Pipeline run(json stages) {
    resolve_types(stages);
    // --input/--output before the tags: a stage typed by its filename's extension follows them.
    override_file(overrides_.input, StageKind::Reader, "--input");
    override_file(overrides_.output, StageKind::Writer, "--output");
    assign_tags();
    apply_overrides();
    validate_params();
    check_formats();
    if (!overrides_.base_dir.empty()) rebase_file_names();
    Pipeline out;
    out.source = problems_.source;
    for (const Draft& d : drafts_) {
      StageNode n;
      n.tag = tags_[&d - drafts_.data()];
      n.json_path = d.path;
      n.definition = d.def;
      out.nodes.push_back(std::move(n));
    }
    if (problems_.any()) return out;
    for (std::size_t i = 0; i < drafts_.size(); ++i) out.nodes[i].params = ParamValues(params_[i]);
    connect(out);
    if (problems_.any()) return out;
    order(out);
    if (problems_.any()) return out;
    resolve_ports(out);
    out.warnings = notes_;
    warn_unused(out);
    return out;
  }

 private:
  const StageRegistry& registry_;
  const PipelineOverrides& overrides_;
  Problems& problems_;
  std::vector<Draft> drafts_;
  std::vector<std::string> tags_;
  std::vector<json> params_;
  std::vector<Problem> notes_;  // warnings from the stages' own checks

  // A problem with parameter `param` of `d`, placed where it was given (file or override).
  Problem param_problem(const Draft& d, const std::string& param, const std::string& message) {
    const auto origin = d.origin.find(param);
    Problem p;
    p.source = problems_.source;
    p.where = clipped(origin != d.origin.end() ? origin->second : d.path + "." + param, 160);
    p.message = clipped(message, 400);
    p.stage = d.def ? d.def->name : std::string();
    p.stage_index = static_cast<std::size_t>(&d - drafts_.data());
    p.param = param;
    if (const auto text = d.given.find(param); text != d.given.end()) p.value = text->second;
    return p;
  }
  Problem& add_param(const Draft& d, const std::string& param, const std::string& message) {
    return problems_.add(param_problem(d, param, message));
  }

  std::vector<std::string> stage_names() const {
    std::vector<std::string> names;
    for (const auto* s : registry_.all()) names.push_back(s->name);
    return names;
  }

  const StageDefinition* from_filename(const std::string& file, bool writer,
                                       const std::string& path) {
    const StageDefinition* def =
        registry_.for_extension(file, writer ? StageKind::Writer : StageKind::Reader);
    if (def == nullptr) {
      problems_.add(path, "cannot tell the format of '" + clipped(file) +
                              "' from its extension (name a \"type\" such as readers.pcd)");
    }
    return def;
  }

  void resolve_types(json& stages) {
    bool after_filter = false;
    for (std::size_t i = 0; i < stages.size(); ++i) {
      Draft d;
      d.path = "pipeline[" + std::to_string(i) + "]";
      json& e = stages[i];
      // A filename is a writer after a filter, and always as the last of several stages (PDAL).
      const bool as_writer = after_filter || (i > 0 && i + 1 == stages.size());
      if (e.is_string()) {
        d.def = from_filename(e.get<std::string>(), as_writer, d.path);
        d.inferred = true;
        d.object = {{"filename", e}};
      } else if (e.is_object()) {
        d.object = e;
        if (e.contains("type")) {
          if (!e["type"].is_string()) {
            problems_.add(d.path + ".type",
                          "expected a stage name string, got " + shown(e["type"]));
          } else {
            const std::string type = e["type"].get<std::string>();
            d.def = registry_.find(type);
            if (d.def == nullptr) {
              problems_.add(d.path + ".type", "unknown stage '" + clipped(type) + "'" +
                                                  did_you_mean(type, stage_names()) +
                                                  "; `cloudforge stages` lists them");
            }
          }
        } else if (e.contains("filename") && e["filename"].is_string()) {
          d.def = from_filename(e["filename"].get<std::string>(), as_writer, d.path);
          d.inferred = true;
        } else {
          problems_.add(d.path, "a stage needs a \"type\" (or a \"filename\" to infer it from)");
        }
        d.object.erase("type");
      } else {
        problems_.add(d.path, "expected a filename string or a stage object, got " + shown(e));
      }
      if (d.def == nullptr || d.def->kind != StageKind::Reader) after_filter = true;
      drafts_.push_back(std::move(d));
    }
  }

  void assign_tags() {
    std::map<std::string, int> seen_types;
    std::set<std::string> given;
    for (const Draft& d : drafts_) {
      if (d.object.contains("tag") && d.object["tag"].is_string())
        given.insert(d.object["tag"].get<std::string>());
    }
    std::set<std::string> used;
    for (Draft& d : drafts_) {
      std::string tag;
      if (d.object.contains("tag")) {
        if (!d.object["tag"].is_string() || d.object["tag"].get<std::string>().empty()) {
          problems_.add(d.path + ".tag",
                        "expected a non-empty string, got " + shown(d.object["tag"]));
        } else {
          tag = d.object["tag"].get<std::string>();
          if (tag.find('.') != std::string::npos) {
            problems_.add(d.path + ".tag",
                          "'" + clipped(tag) +
                              "': tags may not contain '.' (it separates "
                              "the tag from the parameter in --set TAG.PARAM=VALUE)");
          }
          if (!used.insert(tag).second)
            problems_.add(d.path + ".tag", "tag '" + clipped(tag) + "' is used twice");
        }
      }
      if (tag.empty()) {
        const std::string type = d.def ? d.def->name : "stage";
        const int n = ++seen_types[type];
        tag = n == 1 ? type : type + "#" + std::to_string(n);
        while (given.count(tag) || used.count(tag)) tag += "'";
        used.insert(tag);
      }
      tags_.push_back(tag);
    }
  }

  // The one stage a --set / --input / --output refers to, or nullptr (reported).
  Draft* target(const std::string& ref, const std::string& flag) {
    std::vector<Draft*> by_type;
    for (Draft& d : drafts_) {
      if (d.def && d.def->name == ref) by_type.push_back(&d);
    }
    for (std::size_t i = 0; i < drafts_.size(); ++i) {
      // A tag the user gave; a type used as its own tag counts only when one stage has it.
      if (tags_[i] == ref && (drafts_[i].object.contains("tag") || by_type.size() <= 1))
        return &drafts_[i];
    }
    if (by_type.size() == 1) return by_type[0];
    if (by_type.size() > 1) {
      problems_.add(flag, "several stages are " + clipped(ref) + "; name one by its tag");
    } else {
      problems_.add(
          flag, "no stage is tagged or typed '" + clipped(ref) + "'" + did_you_mean(ref, tags_));
    }
    return nullptr;
  }

  void set_param(Draft& d, const std::string& param, const std::string& text,
                 const std::string& flag) {
    const ParamSpec* spec = d.def ? d.def->param(param) : nullptr;
    if (spec == nullptr) {
      std::vector<std::string> names;
      if (d.def)
        for (const auto& p : d.def->params) names.push_back(p.name);
      d.origin[param] = flag;
      d.given[param] = text;
      add_param(d, param,
                "stage " + (d.def ? d.def->name : std::string("?")) + " has no parameter '" +
                    clipped(param) + "'" + did_you_mean(param, names));
      return;
    }
    d.object[param] = *spec->parse_text(text);
    d.origin[param] = flag;
    d.given[param] = text;
  }

  void override_file(const std::optional<std::string>& file, StageKind kind,
                     const std::string& flag) {
    if (!file) return;
    std::vector<Draft*> matches;
    for (Draft& d : drafts_) {
      if (d.def && d.def->kind == kind && d.def->param("filename")) matches.push_back(&d);
    }
    if (matches.size() != 1) {
      problems_.add(flag, "applies to a pipeline with exactly one " +
                              std::string(kind == StageKind::Reader ? "reader" : "writer") +
                              " with a filename; this one has " + std::to_string(matches.size()) +
                              " (use --set TAG.filename=...)");
      return;
    }
    Draft& d = *matches[0];
    d.object["filename"] = *file;
    d.origin["filename"] = flag;
    if (d.inferred) {
      if (const StageDefinition* def = from_filename(*file, kind == StageKind::Writer, flag))
        d.def = def;
    }
  }

  void apply_overrides() {
    // One value per parameter of a stage, however it is named (tag or type): a repeat is a
    // mistake.
    std::map<std::pair<const Draft*, std::string>, std::string> seen;
    for (const auto& [key, text] : overrides_.set) {
      const std::string flag = "--set " + key + "=" + text;
      const std::size_t dot = key.rfind('.');
      if (dot == std::string::npos || dot == 0 || dot + 1 == key.size()) {
        problems_.add(flag, "expected STAGE.PARAM=VALUE (STAGE a tag or a stage type)");
        continue;
      }
      Draft* d = target(key.substr(0, dot), flag);
      if (d == nullptr) continue;
      const std::string param = key.substr(dot + 1);
      if (auto [it, fresh] = seen.emplace(std::pair{d, param}, key + "=" + text); !fresh) {
        problems_.add(flag, param + " is already set by an earlier --set " + clipped(it->second) +
                                " (give each parameter once)");
        continue;
      }
      set_param(*d, param, text, flag);
    }
  }

  // A reader's or writer's type and its file's format agree: readers.pcd never reads an OBJ, and
  // writers.ply never writes XYZ; readers.auto / writers.auto choose by extension.
  void check_formats() {
    for (std::size_t i = 0; i < drafts_.size(); ++i) {
      const Draft& d = drafts_[i];
      if (!d.def || (d.def->kind != StageKind::Reader && d.def->kind != StageKind::Writer))
        continue;
      const json& file = params_[i].contains("filename") ? params_[i]["filename"] : json();
      if (!file.is_string()) continue;
      const std::string name = file.get<std::string>();
      const bool writer = d.def->kind == StageKind::Writer;
      const std::string where =
          d.origin.count("filename") ? d.origin.at("filename") : d.path + ".filename";
      const StageDefinition* by_extension =
          registry_.for_extension(name, writer ? StageKind::Writer : StageKind::Reader);
      if (d.def->extensions.empty()) {
        if (writer && by_extension == nullptr) {
          problems_.add(where, "cannot tell the format of '" + clipped(name) +
                                   "' from its extension (" +
                                   "one of .pcd .ply .obj .xyz .txt .csv .pts .gltf .glb)");
        }
        continue;
      }
      if (by_extension == d.def) continue;
      std::string ext = std::filesystem::path(name).extension().string();
      std::string exts;
      for (const auto& e : d.def->extensions) exts += (exts.empty() ? "" : " ") + e;
      problems_.add(
          where, d.def->name + (writer ? " writes " : " reads ") + exts + " files, but '" +
                     clipped(name) + "' is " + (ext.empty() ? "not one" : clipped(ext)) + " (use " +
                     (by_extension ? by_extension->name + ", or " : std::string()) +
                     (writer ? "writers.auto" : "readers.auto") + " to choose by extension)");
    }
  }

  // Relative file names become names under base_dir, so the run reads what validation checked.
  void rebase_file_names() {
    for (std::size_t i = 0; i < drafts_.size() && i < params_.size(); ++i) {
      if (drafts_[i].def == nullptr) continue;
      for (const std::string& name : file_params(*drafts_[i].def)) {
        const auto it = params_[i].find(name);
        if (it == params_[i].end() || !it->is_string() || it->get<std::string>().empty()) continue;
        const std::filesystem::path file = it->get<std::string>();
        if (file.is_relative()) *it = (overrides_.base_dir / file).string();
      }
    }
  }

  void validate_params() {
    for (Draft& d : drafts_) {
      json values = json::object();
      if (d.def) {
        std::vector<std::string> names;
        for (const auto& p : d.def->params) names.push_back(p.name);
        for (const auto& [key, value] : d.object.items()) {
          if (kReserved.count(key)) continue;
          const ParamSpec* spec = d.def->param(key);
          if (spec == nullptr) {
            add_param(d, key,
                      "unknown parameter '" + clipped(key) + "' for " + d.def->name +
                          did_you_mean(key, names));
          } else if (auto bad = spec->check(value)) {
            add_param(d, key, *bad);
          } else {
            values[key] = value;
          }
        }
        for (const ParamSpec& spec : d.def->params) {
          if (values.contains(spec.name) || d.object.contains(spec.name)) continue;
          if (spec.required) {
            Problem& p = problems_.add(d.path, d.def->name + " needs the parameter '" + spec.name +
                                                   "' (" + spec.expectation() + ")");
            p.stage = d.def->name;
            p.stage_index = static_cast<std::size_t>(&d - drafts_.data());
            p.param = spec.name;
          } else {
            values[spec.name] = spec.default_value;
          }
        }
        // Checks across parameters, once each value passed its own.
        if (d.def->check && values.size() == d.def->params.size()) {
          for (const ParamProblem& bad : d.def->check(ParamValues(values))) {
            std::string at = bad.param;
            for (const std::string& other : bad.also) {
              if (!d.object.contains(at) && d.object.contains(other)) at = other;
            }
            if (bad.warning) {
              notes_.push_back(param_problem(d, at, bad.message));
            } else {
              add_param(d, at, bad.message);
            }
          }
        }
      }
      params_.push_back(std::move(values));
    }
  }

  std::size_t index_of_tag(const std::string& tag) const {
    return static_cast<std::size_t>(std::find(tags_.begin(), tags_.end(), tag) - tags_.begin());
  }

  void connect(Pipeline& p) {
    for (std::size_t i = 0; i < drafts_.size(); ++i) {
      Draft& d = drafts_[i];
      StageNode& node = p.nodes[i];
      const auto& ports = d.def->inputs;
      if (d.object.contains("inputs")) {
        json in = d.object["inputs"];
        if (in.is_string()) in = json::array({in});
        if (!in.is_array()) {
          problems_.add(d.path + ".inputs", "expected a tag or a list of tags, got " + shown(in));
          continue;
        }
        for (const json& t : in) {
          const std::string tag = t.is_string()
                                      ? t.get<std::string>()
                                      : t.dump(-1, ' ', false, json::error_handler_t::replace);
          const std::size_t j = index_of_tag(tag);
          if (!t.is_string() || j == tags_.size()) {
            problems_.add(d.path + ".inputs",
                          "no stage is tagged '" + clipped(tag) + "'" + did_you_mean(tag, tags_));
          } else if (j == i) {
            problems_.add(d.path + ".inputs", "a stage cannot be its own input");
          } else {
            node.inputs.push_back(j);
          }
        }
        if (ports.empty() && !in.empty()) {
          problems_.add(d.path + ".inputs", d.def->name + " takes no inputs");
          continue;
        }
      } else if (!ports.empty()) {
        // PDAL's rule: the previous stage, or every consecutive reader just before this stage.
        std::size_t j = i;
        while (j > 0 && drafts_[j - 1].def->kind == StageKind::Reader &&
               drafts_[j - 1].def->inputs.empty())
          --j;
        if (j < i) {
          for (std::size_t k = j; k < i; ++k) node.inputs.push_back(k);
        } else if (i > 0) {
          node.inputs.push_back(i - 1);
        }
      }
      const bool variadic = ports.size() == 1 && ports[0].variadic;
      if (!ports.empty() && node.inputs.empty()) {
        problems_.add(d.path, d.def->name +
                                  " needs an input, but nothing comes before it "
                                  "(give it \"inputs\" or put a reader first)");
      } else if (!variadic && !ports.empty() && node.inputs.size() != ports.size()) {
        problems_.add(d.path, d.def->name + " takes " + std::to_string(ports.size()) +
                                  " input(s) but is given " + std::to_string(node.inputs.size()) +
                                  " (merge them first with filters.merge)");
      }
    }
  }

  void order(Pipeline& p) {
    const std::size_t n = p.nodes.size();
    std::vector<std::size_t> pending(n, 0);
    std::vector<std::vector<std::size_t>> consumers(n);
    for (std::size_t i = 0; i < n; ++i) {
      pending[i] = p.nodes[i].inputs.size();
      for (std::size_t j : p.nodes[i].inputs) consumers[j].push_back(i);
    }
    // Kahn's algorithm, taking the lowest declared index first so the order is the file's order
    // wherever the graph allows.
    std::set<std::size_t> ready;
    for (std::size_t i = 0; i < n; ++i) {
      if (pending[i] == 0) ready.insert(i);
    }
    while (!ready.empty()) {
      const std::size_t i = *ready.begin();
      ready.erase(ready.begin());
      p.order.push_back(i);
      for (std::size_t c : consumers[i]) {
        if (--pending[c] == 0) ready.insert(c);
      }
    }
    if (p.order.size() != n) report_cycles(p, pending);
  }

  // Names exactly the stages on each cycle, not the stages downstream of one: every stage left
  // unordered has an unordered input, so following those inputs must come back to a stage.
  void report_cycles(const Pipeline& p, const std::vector<std::size_t>& pending) {
    const std::size_t n = p.nodes.size();
    std::vector<int> state(n, 0);  // 0 unvisited, 1 on the current walk, 2 done
    for (std::size_t start = 0; start < n; ++start) {
      if (pending[start] == 0 || state[start] != 0) continue;
      std::vector<std::size_t> walk;
      std::size_t at = start;
      while (state[at] == 0) {
        state[at] = 1;
        walk.push_back(at);
        for (std::size_t j : p.nodes[at].inputs) {
          if (pending[j] > 0) {
            at = j;
            break;
          }
        }
      }
      if (state[at] == 1) {
        std::vector<std::size_t> cycle(std::find(walk.begin(), walk.end(), at), walk.end());
        std::sort(cycle.begin(), cycle.end());
        std::string names;
        for (std::size_t i : cycle) names += (names.empty() ? "" : ", ") + clipped(p.nodes[i].tag);
        problems_.add("inputs", "the stages " + names + " depend on each other in a cycle");
      }
      for (std::size_t i : walk) state[i] = 2;
    }
  }

  // What input port `port` of `node` accepts; writers.auto accepts what its file's format holds.
  PortTypes accepted(const StageNode& node, const PortSpec& port) const {
    const StageDefinition& def = *node.definition;
    if (def.kind == StageKind::Writer && def.extensions.empty() && node.params.has("filename")) {
      if (const auto* w =
              registry_.for_extension(node.params.text("filename"), StageKind::Writer)) {
        return w->inputs.at(0).types;
      }
    }
    return port.types;
  }

  void resolve_ports(Pipeline& p) {
    for (std::size_t i : p.order) {
      StageNode& node = p.nodes[i];
      const StageDefinition& def = *node.definition;
      PortTypes in_type = 0;
      for (std::size_t k = 0; k < node.inputs.size(); ++k) {
        const StageNode& from = p.nodes[node.inputs[k]];
        const PortSpec& port = def.inputs[std::min(k, def.inputs.size() - 1)];
        const PortTypes takes = accepted(node, port);
        if ((from.output & takes) == 0 || (from.output & ~takes) != 0) {
          auto [message, hint] = port_mismatch(def, port, takes, from);
          Problem& problem = problems_.add(drafts_[i].path, message);
          problem.stage = def.name;
          problem.stage_index = i;
          problem.hint = hint;
        }
        in_type |= from.output;
      }
      if (in_type == (kPointCloud | kMesh) && def.inputs.size() == 1 && def.inputs[0].variadic) {
        problems_.add(drafts_[i].path, def.name +
                                           " takes point clouds or meshes, not both (use "
                                           "mesh.to_points on the meshes)");
      }
      if (def.output_for)
        node.output = def.output_for(node.params);
      else if (!def.inputs.empty() && (def.output & (def.output - 1)) != 0)
        node.output = in_type;
      else
        node.output = def.output;
      // Decided once here, so the run reads the file as what validation promised downstream.
      if (node.params.has("as") && node.params.text("as") == "auto") {
        json params = node.params.json();
        params["as"] = node.output == kMesh ? "mesh" : "point_cloud";
        node.params = ParamValues(std::move(params));
      }
    }
  }

  // What is wrong, and what to do about it (empty when nothing simple helps).
  static std::pair<std::string, std::string> port_mismatch(const StageDefinition& def,
                                                           const PortSpec& port, PortTypes takes,
                                                           const StageNode& from) {
    if (from.output == kMesh && (takes & kPointCloud) != 0) {
      return {def.name + " takes a point cloud; got a mesh from " + clipped(from.tag),
              "use mesh.to_points to drop the faces"};
    }
    if (from.output == kPointCloud && takes == kMesh) {
      // A reader decides by peeking at its file: say which file had no faces (or none to read).
      const std::string file = from.params.has("filename") ? from.params.text("filename") : "";
      std::error_code ec;
      if (!file.empty() && !std::filesystem::exists(file, ec)) {
        return {clipped(from.tag) + ": " + clipped(file) + ": no such file", ""};
      }
      return {
          def.name + " takes a mesh; got a point cloud from " + clipped(from.tag) +
              (file.empty() ? "" : " ('" + clipped(file) + "' holds no faces or cannot be read)"),
          ""};
    }
    return {def.name + " input '" + port.name + "' takes " + port_types_name(takes) + " but " +
                clipped(from.tag) + " gives " + port_types_name(from.output),
            ""};
  }

  void warn_unused(Pipeline& p) {
    std::vector<bool> used(p.nodes.size(), false);
    for (const StageNode& n : p.nodes) {
      for (std::size_t j : n.inputs) used[j] = true;
    }
    for (std::size_t i = 0; i < p.nodes.size(); ++i) {
      if (!used[i] && p.nodes[i].definition->kind != StageKind::Writer) {
        p.warnings.push_back(
            Problem{.source = problems_.source,
                    .where = p.nodes[i].json_path,
                    .stage = p.nodes[i].definition->name,
                    .stage_index = i,
                    .message = "the output of " + p.nodes[i].tag + " is not used by any stage"});
      }
    }
  }
};

}  // namespace

std::vector<std::string> file_params(const StageDefinition& definition) {
  std::vector<std::string> names;
  for (const ParamSpec& spec : definition.params) {
    if (spec.type == ParamType::Path) names.push_back(spec.name);
  }
  for (const auto* list : {&definition.input_patterns, &definition.output_files}) {
    for (const std::string& name : *list) {
      if (std::find(names.begin(), names.end(), name) == names.end()) names.push_back(name);
    }
  }
  return names;
}

std::string Problem::text() const {
  std::string s = source;
  if (!where.empty()) s += (s.empty() ? "" : ": ") + where;
  return s + (s.empty() ? "" : ": ") + message + (hint.empty() ? "" : ": " + hint);
}

namespace {
std::string problem_lines(const std::vector<Problem>& problems) {
  std::vector<std::string> lines;
  for (const Problem& p : problems) lines.push_back(p.text());
  return join_lines(lines);
}
}  // namespace

PipelineError::PipelineError(std::vector<Problem> problems, bool usage)
    : Error(problem_lines(problems)), problems_(std::move(problems)), usage_(usage) {}

PipelineError::PipelineError(const std::string& source, const std::string& message)
    : PipelineError({Problem{.source = source, .message = message}}) {}

Pipeline parse_pipeline(const std::string& text, const std::string& source,
                        const StageRegistry& registry, const PipelineOverrides& overrides) {
  const json root = detail::parse_json_text(text, source);
  Problems problems{source, {}};
  json stages = root.is_object() && root.contains("pipeline") ? root["pipeline"] : root;
  if (!stages.is_array()) {
    throw PipelineError(source, "expected a list of stages, or an object {\"pipeline\": [...]}");
  }
  if (stages.empty()) throw PipelineError(source, "the pipeline has no stages");
  substitute(stages, overrides.variables, "pipeline", problems);
  Parser parser(registry, overrides, problems);
  Pipeline p = parser.run(std::move(stages));
  if (problems.any())
    throw PipelineError(problems.list, problems.from_flags == problems.list.size());
  return p;
}

Pipeline load_pipeline(const std::string& path, const StageRegistry& registry,
                       const PipelineOverrides& overrides) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path, "cannot open the pipeline file");
  std::ostringstream s;
  s << in.rdbuf();
  return parse_pipeline(s.str(), path, registry, overrides);
}

}  // namespace cloudforge::pipeline
