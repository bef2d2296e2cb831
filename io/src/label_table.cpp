// SPDX-License-Identifier: AGPL-3.0-or-later
// Label tables (JSON, ITK-SNAP label descriptions, 3D Slicer colour tables, TSV), the
// `--structure LABEL[=NAME]` option and the choice of structures of a label map.
#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "tetdrill/core/error.h"
#include "tetdrill/io/label_map.h"

namespace tetdrill::io {

namespace fs = std::filesystem;

namespace {

bool toLabel(const std::string& text, std::int32_t& out) {
  if (text.empty()) return false;
  const char* b = text.c_str();
  char* e = nullptr;
  const long v = std::strtol(b, &e, 10);
  if (e == b || *e != '\0' || v < 0 || v > 0x7fffffff) return false;
  out = static_cast<std::int32_t>(v);
  return true;
}

std::uint8_t colourByte(const nlohmann::json& v, const std::string& where) {
  if (!v.is_number() || v.get<double>() < 0 || v.get<double>() > 255) {
    throw InputError(where + ": colour components must be numbers 0..255");
  }
  return static_cast<std::uint8_t>(v.get<double>() + 0.5);
}

void addJsonEntry(LabelTable& t, std::int32_t label, const nlohmann::json& v,
                  const std::string& where) {
  SegmentInfo s;
  s.label = label;
  if (v.is_string()) {
    s.name = v.get<std::string>();
  } else if (v.is_object()) {
    if (!v.contains("name") || !v["name"].is_string()) throw InputError(where + ": no \"name\"");
    s.name = v["name"].get<std::string>();
    const char* key = v.contains("color") ? "color" : (v.contains("colour") ? "colour" : nullptr);
    if (key != nullptr) {
      const auto& c = v[key];
      if (!c.is_array() || c.size() < 3) throw InputError(where + ": colour is not [r, g, b]");
      s.rgb = {colourByte(c[0], where), colourByte(c[1], where), colourByte(c[2], where)};
      s.hasColour = true;
    }
  } else {
    throw InputError(where + ": expected a name or {\"name\": ..., \"color\": [r, g, b]}");
  }
  if (s.name.empty()) throw InputError(where + ": empty name");
  if (!t.entries.emplace(label, s).second) {
    throw InputError(where + ": label " + std::to_string(label) + " given twice");
  }
}

LabelTable readJsonTable(const std::string& text, const std::string& file) {
  LabelTable t;
  t.file = file;
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const std::exception& e) {
    throw InputError(file + ": not valid JSON (" + std::string(e.what()) + ")");
  }
  if (j.is_object()) {
    for (const auto& [key, value] : j.items()) {
      std::int32_t label = 0;
      if (!toLabel(key, label)) throw InputError(file + ": key '" + key + "' is not a label");
      addJsonEntry(t, label, value, file + ": label " + key);
    }
  } else if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i) {
      const auto& e = j[i];
      const std::string where = file + ": entry " + std::to_string(i);
      if (!e.is_object() || !e.contains("label") || !e["label"].is_number_integer()) {
        throw InputError(where + ": no integer \"label\"");
      }
      const auto v = e["label"].get<long long>();
      if (v < 0 || v > 0x7fffffff) throw InputError(where + ": label out of range");
      addJsonEntry(t, static_cast<std::int32_t>(v), e, where);
    }
  } else {
    throw InputError(file + ": expected a JSON object or array of labels");
  }
  return t;
}

// ITK-SNAP: IDX R G B A VIS MSH "LABEL"; Slicer: label name R G B A; TSV: label name.
LabelTable readTextTable(const std::string& text, const std::string& file) {
  LabelTable t;
  t.file = file;
  std::istringstream in(text);
  std::string line;
  int lineNo = 0;
  bool firstData = true;
  while (std::getline(in, line)) {
    ++lineNo;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::size_t start = line.find_first_not_of(" \t");
    if (start == std::string::npos || line[start] == '#') continue;
    const std::string where = file + ":" + std::to_string(lineNo);
    SegmentInfo s;
    std::vector<std::string> numbers;
    const std::size_t quote = line.find('"');
    if (quote != std::string::npos) {  // ITK-SNAP
      const std::size_t end = line.find('"', quote + 1);
      if (end == std::string::npos) throw InputError(where + ": unterminated quoted label name");
      s.name = line.substr(quote + 1, end - quote - 1);
      std::istringstream f(line.substr(0, quote));
      for (std::string w; f >> w;) numbers.push_back(w);
      if (numbers.size() < 4) throw InputError(where + ": expected IDX R G B A VIS MSH \"NAME\"");
      numbers.resize(4);  // IDX R G B
    } else {
      std::string sep = line.find('\t') != std::string::npos ? "\t" : " ";
      std::vector<std::string> words;
      if (sep == "\t") {
        std::istringstream f(line);
        for (std::string w; std::getline(f, w, '\t');) words.push_back(w);
      } else {
        std::istringstream f(line);
        for (std::string w; f >> w;) words.push_back(w);
      }
      std::int32_t probe = 0;
      if (firstData && !words.empty() && !toLabel(words[0], probe)) {
        firstData = false;  // a header line such as "label<TAB>name"
        continue;
      }
      if (words.size() < 2) throw InputError(where + ": expected LABEL NAME [R G B [A]]");
      numbers.push_back(words[0]);
      s.name = words[1];
      if (words.size() >= 5) numbers.insert(numbers.end(), words.begin() + 2, words.begin() + 5);
    }
    firstData = false;
    if (!toLabel(numbers[0], s.label)) {
      throw InputError(where + ": '" + numbers[0] + "' is not a label value");
    }
    if (numbers.size() >= 4) {
      for (int c = 0; c < 3; ++c) {
        std::int32_t v = 0;
        if (!toLabel(numbers[1 + c], v) || v > 255) {
          throw InputError(where + ": colour '" + numbers[1 + c] + "' is not 0..255");
        }
        s.rgb[c] = static_cast<std::uint8_t>(v);
      }
      s.hasColour = true;
    }
    if (s.name.empty()) throw InputError(where + ": empty name");
    if (!t.entries.emplace(s.label, s).second) {
      throw InputError(where + ": label " + std::to_string(s.label) + " given twice");
    }
  }
  if (t.entries.empty()) throw InputError(file + ": no labels in the table");
  return t;
}

}  // namespace

LabelTable readLabelTable(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file.string() + ": cannot open label table");
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  const std::size_t first = text.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) throw InputError(file.string() + ": empty label table");
  if (text[first] == '{' || text[first] == '[') return readJsonTable(text, file.string());
  return readTextTable(text, file.string());
}

StructureChoice parseStructureChoice(const std::string& text) {
  StructureChoice c;
  const std::size_t eq = text.find('=');
  const std::string number = text.substr(0, eq);
  if (!toLabel(number, c.label) || c.label == 0) {
    throw InputError("--structure: '" + text + "' is not LABEL[=NAME] with a label > 0");
  }
  if (eq != std::string::npos) {
    c.name = text.substr(eq + 1);
    if (c.name.empty()) throw InputError("--structure: '" + text + "' has an empty name");
  }
  return c;
}

std::vector<StructureSpec> chooseStructures(const LabelVolume& labels, const LabelTable* table,
                                            const std::vector<StructureChoice>& choices,
                                            const std::vector<std::int32_t>& boneLabels) {
  // What the file says, by (label in layer 0) for single-layer maps; segments keep their layers.
  std::vector<StructureSpec> out;
  const auto fromFile = [&](std::int32_t label) -> const SegmentInfo* {
    for (const auto& s : labels.segments)
      if (s.label == label && (labels.layers.size() == 1 || s.layer == 0)) return &s;
    return nullptr;
  };
  std::vector<std::int32_t> missing;
  const auto resolve = [&](std::int32_t label, const std::string& given) {
    StructureSpec spec;
    spec.segment.label = label;
    const SegmentInfo* f = fromFile(label);
    if (f != nullptr) spec.segment = *f;
    const SegmentInfo* t = nullptr;
    if (table != nullptr) {
      const auto it = table->entries.find(label);
      if (it != table->entries.end()) t = &it->second;
    }
    if (f == nullptr && t != nullptr) spec.segment = *t;
    if (!given.empty()) spec.segment.name = given;
    if (!spec.segment.hasColour && t != nullptr && t->hasColour) spec.segment.rgb = t->rgb;
    if (!spec.segment.hasColour && (t == nullptr || !t->hasColour)) {
      spec.segment.rgb = defaultColour(label);
    }
    spec.bone = std::find(boneLabels.begin(), boneLabels.end(), label) != boneLabels.end();
    if (spec.segment.name.empty() && spec.bone) spec.segment.name = "bone_" + std::to_string(label);
    if (spec.segment.name.empty()) missing.push_back(label);
    out.push_back(spec);
  };
  if (!choices.empty()) {
    std::set<std::int32_t> seen;
    for (const auto& c : choices) {
      if (!seen.insert(c.label).second) {
        throw InputError("--structure: label " + std::to_string(c.label) + " given twice");
      }
      resolve(c.label, c.name);
    }
    for (std::int32_t b : boneLabels)
      if (seen.insert(b).second) resolve(b, "");
  } else if (!labels.segments.empty() && labels.layers.size() > 1) {
    for (const auto& s : labels.segments) {
      StructureSpec spec;
      spec.segment = s;
      if (!s.hasColour) spec.segment.rgb = defaultColour(s.label);
      spec.bone = std::find(boneLabels.begin(), boneLabels.end(), s.label) != boneLabels.end();
      out.push_back(spec);
    }
  } else {
    for (std::int32_t l : labels.labelsPresent(0)) resolve(l, "");
  }
  if (!missing.empty()) {
    std::string list;
    for (std::int32_t m : missing) list += (list.empty() ? "" : ", ") + std::to_string(m);
    throw InputError(labels.file + ": label values not in the table: " + list +
                     (table != nullptr ? " (table " + table->file + ")"
                                       : " (give --label-table or --structure LABEL=NAME)"));
  }
  if (out.empty()) throw InputError(labels.file + ": no structures (every voxel is 0)");
  for (const auto& s : out) {
    if (labels.count(s.segment.label, s.segment.layer) == 0) {
      throw InputError(labels.file + ": empty structure '" + s.segment.name + "' (label " +
                       std::to_string(s.segment.label) + " has no voxel" +
                       (labels.notes.empty() ? "" : " inside the CT") + ")");
    }
  }
  return out;
}

}  // namespace tetdrill::io
