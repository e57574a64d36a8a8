#pragma once
// A scene file's text as JSON: malformed JSON is an error naming its line and column, and a key
// given twice in one object (which JSON parsers silently resolve) one naming its pointer.

#include <string>

#include "json_node.h"
#include "penumbra/load_times.h"

namespace penumbra::scene {

/// Parses `text`, the file `name`'s; the parse's and the duplicate check's times go to `times`.
json parse_json_document(const std::string& text, const std::string& name, LoadTimes& times);

}  // namespace penumbra::scene
