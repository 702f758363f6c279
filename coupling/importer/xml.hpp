// modelDescription.xml as an element tree, read with libxml2 (a modelDescription.xml comes from a
// third party, so it is untrusted input). What is accepted: a well-formed XML 1.0 document in
// UTF-8 (or in an encoding its declaration names), with the prolog, comments, processing
// instructions, CDATA sections, the five predefined entities and character references; a
// DOCTYPE is tolerated but never loaded. What is refused, each with one line naming the XML line:
//   - a document larger than max_document_bytes (checked before parsing) or with elements nested
//     deeper than max_element_depth (checked while the tree is converted);
//   - any entity declaration (internal, external or parameter): parsing stops at it, so nothing
//     is ever fetched (no network, no file) or expanded (no "billion laughs");
//   - a reference to any other entity, and anything libxml2 finds not well-formed (including
//     bytes that are not valid in the document's encoding).
// Namespaces are not interpreted: a prefixed name keeps its prefix ("xsi:schemaLocation") and
// xmlns declarations are listed among the attributes. Errors throw ModelDescriptionError.
#pragma once
#include <cstddef>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "coupling/importer/error.hpp"

namespace sscm::importer::xml {

/// Largest document parse() accepts, in bytes. The FMUs this project builds describe a few
/// dozen variables in a few kB; 16 MiB leaves room for descriptions with ~100k variables while
/// bounding libxml2's tree (several times the document size) to a few hundred MB.
inline constexpr std::size_t max_document_bytes = std::size_t{16} << 20;
/// Deepest element nesting parse() accepts (the root is depth 1). FMI 2.0's schema nests at most
/// 5 levels (fmiModelDescription/TypeDefinitions/SimpleType/Enumeration/Item); the rest is room
/// for the free-form content of VendorAnnotations.
inline constexpr int max_element_depth = 32;

struct Element {
  std::string name;
  std::vector<std::pair<std::string, std::string>> attributes;  // in document order, decoded
  std::vector<Element> children;
  std::string text;  // character data directly inside this element, concatenated, decoded
  int line = 0;      // the line libxml2 gives the start tag (1-based; where the tag ends)

  /// The attribute's value, or nullptr when absent.
  const std::string* attribute(std::string_view key) const;
  /// The first child element called `child_name`, or nullptr.
  const Element* child(std::string_view child_name) const;
};

/// Parses a whole document and returns its root element. Throws ModelDescriptionError with one
/// line, "XML line N: what" (or "XML: what" where no line is known).
Element parse(std::string_view document);

}  // namespace sscm::importer::xml
