// modelDescription.xml through libxml2; what is accepted and refused is in xml.hpp. libxml2
// builds its tree, which is then converted into xml::Element (checking the depth on the way) and
// freed, so no libxml2 type leaves this file.
#include "coupling/importer/xml.hpp"

#include <libxml/parser.h>
#include <libxml/tree.h>
#include <libxml/xmlerror.h>
#include <libxml/xmlversion.h>

#include <memory>
#include <optional>

namespace sscm::importer::xml {
namespace {

// The options of every parse. Absent on purpose: XML_PARSE_NOENT (would substitute entities),
// XML_PARSE_DTDLOAD / DTDATTR / DTDVALID (would load an external DTD), XML_PARSE_XINCLUDE,
// XML_PARSE_HUGE (lifts libxml2's own limits on depth, name and text lengths) and
// XML_PARSE_RECOVER (would return a tree for a broken document).
constexpr int parse_options = XML_PARSE_NONET | XML_PARSE_NOERROR | XML_PARSE_NOWARNING | XML_PARSE_BIG_LINES
#if LIBXML_VERSION >= 21300
                              | XML_PARSE_NO_XXE
#endif
    ;

// libxml2 2.12 made the error argument of xmlStructuredErrorFunc const; take whichever it is.
template <class>
struct SecondArgument;
template <class R, class A, class B>
struct SecondArgument<R (*)(A, B)> {
  using type = B;
};
using ErrorPointer = SecondArgument<xmlStructuredErrorFunc>::type;

// What one parse found, reached from the SAX callbacks through the context's _private.
struct ParseState {
  std::optional<std::string> refusal;  // set by our own callbacks (entity declarations)
  std::optional<std::string> first_error;
  std::optional<std::string> first_fatal_error;
};

// One line: libxml2 messages end with a newline and some have more lines.
std::string one_line(std::string_view text) {
  std::string s;
  for (char c : text) s += (c == '\n' || c == '\r') ? ' ' : c;
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s;
}

std::string located(long line, std::string_view what) {
  return (line > 0 ? "XML line " + std::to_string(line) + ": " : std::string("XML: ")) + std::string(what);
}

ParseState& state_of(void* ctx) {
  return *static_cast<ParseState*>(static_cast<xmlParserCtxtPtr>(ctx)->_private);
}

void on_error(void* ctx, ErrorPointer error) {
  if (!ctx || !error || error->level < XML_ERR_ERROR) return;
  ParseState& state = state_of(ctx);
  const std::string text =
      located(error->line, one_line(error->message ? error->message : "unspecified libxml2 error"));
  if (!state.first_error) state.first_error = text;
  if (error->level == XML_ERR_FATAL && !state.first_fatal_error) state.first_fatal_error = text;
}

// Any entity declaration stops the parse: a modelDescription.xml needs none, and refusing the
// declaration itself means no entity is ever resolved, fetched or expanded.
void refuse_entity(void* ctx, const xmlChar* name, bool parameter) {
  auto* ctxt = static_cast<xmlParserCtxtPtr>(ctx);
  ParseState& state = state_of(ctx);
  if (!state.refusal) {
    const long line = ctxt->input ? ctxt->input->line : 0;
    state.refusal = located(line, std::string("declaration of entity '") + (parameter ? "%" : "") +
                                      reinterpret_cast<const char*>(name) +
                                      "' refused (entity declarations are not allowed)");
  }
  xmlStopParser(ctxt);
}

void on_entity_declaration(void* ctx, const xmlChar* name, int type, const xmlChar*, const xmlChar*,
                           xmlChar*) {
  refuse_entity(ctx, name, type == XML_INTERNAL_PARAMETER_ENTITY || type == XML_EXTERNAL_PARAMETER_ENTITY);
}

void on_unparsed_entity_declaration(void* ctx, const xmlChar* name, const xmlChar*, const xmlChar*,
                                    const xmlChar*) {
  refuse_entity(ctx, name, false);
}

std::string text_of(const xmlChar* s) { return s ? reinterpret_cast<const char*>(s) : std::string(); }

std::string qualified_name(const xmlNs* ns, const xmlChar* name) {
  return ns && ns->prefix ? text_of(ns->prefix) + ":" + text_of(name) : text_of(name);
}

[[noreturn]] void refuse_entity_reference(const xmlNode* node) {
  throw ModelDescriptionError(located(
      xmlGetLineNo(node), "reference to entity '&" + text_of(node->name) +
                              ";' refused (only &amp; &lt; &gt; &quot; &apos; and character references)"));
}

// The decoded value of an attribute: its text children (libxml2 has already replaced the
// predefined entities and character references).
std::string attribute_value(const xmlAttr* attribute, const xmlNode* owner) {
  std::string value;
  for (const xmlNode* c = attribute->children; c; c = c->next) {
    if (c->type == XML_ENTITY_REF_NODE) refuse_entity_reference(owner);
    if (c->type == XML_TEXT_NODE) value += text_of(c->content);
  }
  return value;
}

Element convert(const xmlNode* node, int depth) {
  Element e;
  e.name = qualified_name(node->ns, node->name);
  e.line = static_cast<int>(xmlGetLineNo(node));
  if (depth > max_element_depth)
    throw ModelDescriptionError(located(e.line, "<" + e.name + "> is nested " + std::to_string(depth) +
                                                    " elements deep; at most " +
                                                    std::to_string(max_element_depth) + " are allowed"));
  for (const xmlNs* ns = node->nsDef; ns; ns = ns->next)
    e.attributes.emplace_back(ns->prefix ? "xmlns:" + text_of(ns->prefix) : std::string("xmlns"),
                              text_of(ns->href));
  for (const xmlAttr* a = node->properties; a; a = a->next)
    e.attributes.emplace_back(qualified_name(a->ns, a->name), attribute_value(a, node));
  for (const xmlNode* c = node->children; c; c = c->next) {
    switch (c->type) {
      case XML_ELEMENT_NODE:
        e.children.push_back(convert(c, depth + 1));
        break;
      case XML_TEXT_NODE:
      case XML_CDATA_SECTION_NODE:
        e.text += text_of(c->content);
        break;
      case XML_ENTITY_REF_NODE:
        refuse_entity_reference(c);
      default:  // comments, processing instructions
        break;
    }
  }
  return e;
}

struct ContextDeleter {
  void operator()(xmlParserCtxt* c) const { xmlFreeParserCtxt(c); }
};
struct DocumentDeleter {
  void operator()(xmlDoc* d) const { xmlFreeDoc(d); }
};

}  // namespace

const std::string* Element::attribute(std::string_view key) const {
  for (const auto& [k, v] : attributes)
    if (k == key) return &v;
  return nullptr;
}

const Element* Element::child(std::string_view child_name) const {
  for (const Element& c : children)
    if (c.name == child_name) return &c;
  return nullptr;
}

Element parse(std::string_view document) {
  if (document.size() > max_document_bytes)
    throw ModelDescriptionError(located(0, "the document has " + std::to_string(document.size()) +
                                               " bytes; at most " + std::to_string(max_document_bytes) +
                                               " are allowed"));
  if (document.empty()) throw ModelDescriptionError(located(0, "the document is empty"));
  static const bool initialised = (xmlInitParser(), true);  // once, thread-safely
  (void)initialised;

  const std::unique_ptr<xmlParserCtxt, ContextDeleter> ctxt(xmlNewParserCtxt());
  if (!ctxt || !ctxt->sax) throw ModelDescriptionError(located(0, "libxml2 could not create a parser"));
  ParseState state;
  ctxt->_private = &state;
  ctxt->sax->serror = on_error;
  ctxt->sax->entityDecl = on_entity_declaration;
  ctxt->sax->unparsedEntityDecl = on_unparsed_entity_declaration;

  const std::unique_ptr<xmlDoc, DocumentDeleter> doc(
      xmlCtxtReadMemory(ctxt.get(), document.data(), static_cast<int>(document.size()),
                        "modelDescription.xml", nullptr, parse_options));
  if (state.refusal) throw ModelDescriptionError(*state.refusal);
  if (!doc || !ctxt->wellFormed) {
    if (state.first_fatal_error) throw ModelDescriptionError(*state.first_fatal_error);
    if (state.first_error) throw ModelDescriptionError(*state.first_error);
    throw ModelDescriptionError(located(0, "not a well-formed document"));
  }
  const xmlNode* root = xmlDocGetRootElement(doc.get());
  if (!root) throw ModelDescriptionError(located(0, "no root element"));
  return convert(root, 1);
}

}  // namespace sscm::importer::xml
