// A small non-validating XML parser, enough for FMI modelDescription.xml files: an optional
// byte-order mark, the <?xml ...?> prolog and other processing instructions, comments, a
// DOCTYPE without internal subset, elements, attributes quoted with ' or ", CDATA sections, and
// the entities &amp; &lt; &gt; &quot; &apos; &#N; &#xH; (written out as UTF-8). No namespaces,
// no DTD entities. Errors throw ModelDescriptionError with the line number.
#pragma once
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "coupling/importer/error.hpp"

namespace sscm::importer::xml {

struct Element {
  std::string name;
  std::vector<std::pair<std::string, std::string>> attributes;  // in document order, decoded
  std::vector<Element> children;
  std::string text;  // character data directly inside this element, concatenated, decoded
  int line = 0;      // where the start tag begins (1-based)

  /// The attribute's value, or nullptr when absent.
  const std::string* attribute(std::string_view key) const;
  /// The first child element called `child_name`, or nullptr.
  const Element* child(std::string_view child_name) const;
};

/// Parses a whole document and returns its root element.
Element parse(std::string_view document);

}  // namespace sscm::importer::xml
