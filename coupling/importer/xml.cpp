// XML parser for modelDescription.xml; scope and limits in xml.hpp.
#include "coupling/importer/xml.hpp"

#include <algorithm>
#include <charconv>

namespace sscm::importer::xml {
namespace {

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }
bool is_name_start(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_' || c == ':' ||
         static_cast<unsigned char>(c) >= 0x80;
}
bool is_name_char(char c) { return is_name_start(c) || (c >= '0' && c <= '9') || c == '-' || c == '.'; }

void append_utf8(std::string& out, unsigned long cp) {
  if (cp < 0x80) {
    out += static_cast<char>(cp);
  } else if (cp < 0x800) {
    out += static_cast<char>(0xC0 | (cp >> 6));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  } else if (cp < 0x10000) {
    out += static_cast<char>(0xE0 | (cp >> 12));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  } else {
    out += static_cast<char>(0xF0 | (cp >> 18));
    out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  }
}

class Parser {
 public:
  explicit Parser(std::string_view doc) : doc_(doc) {}

  Element document() {
    if (doc_.substr(0, 3) == "\xEF\xBB\xBF") pos_ = 3;
    skip_misc();
    if (at_end() || peek() != '<') fail("expected the root element");
    Element root = element();
    skip_misc();
    if (!at_end()) fail("content after the root element");
    return root;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    const int line =
        1 + static_cast<int>(std::count(
                doc_.begin(), doc_.begin() + static_cast<std::ptrdiff_t>(std::min(pos_, doc_.size())), '\n'));
    throw ModelDescriptionError("XML line " + std::to_string(line) + ": " + what);
  }
  bool at_end() const { return pos_ >= doc_.size(); }
  char peek() const { return doc_[pos_]; }
  bool starts_with(std::string_view s) const { return doc_.substr(pos_, s.size()) == s; }
  // Line of the current position, counted incrementally (positions only move forward).
  int line_here() {
    line_ += static_cast<int>(std::count(doc_.begin() + static_cast<std::ptrdiff_t>(line_pos_),
                                         doc_.begin() + static_cast<std::ptrdiff_t>(pos_), '\n'));
    line_pos_ = pos_;
    return line_;
  }
  void skip_space() {
    while (!at_end() && is_space(peek())) ++pos_;
  }
  void expect(std::string_view s) {
    if (!starts_with(s)) fail("expected '" + std::string(s) + "'");
    pos_ += s.size();
  }
  // Moves past the next `terminator`; fails with `what` when there is none.
  std::string_view until(std::string_view terminator, const char* what) {
    const std::size_t end = doc_.find(terminator, pos_);
    if (end == std::string_view::npos) fail(what);
    const std::string_view body = doc_.substr(pos_, end - pos_);
    pos_ = end + terminator.size();
    return body;
  }

  // Whitespace, comments, processing instructions and a DOCTYPE outside the root.
  void skip_misc() {
    for (;;) {
      skip_space();
      if (starts_with("<?")) {
        pos_ += 2;
        until("?>", "unterminated processing instruction");
      } else if (starts_with("<!--")) {
        comment();
      } else if (starts_with("<!DOCTYPE")) {
        const std::string_view body = until(">", "unterminated DOCTYPE");
        if (body.find('[') != std::string_view::npos)
          fail("DOCTYPE with an internal subset is not supported");
      } else {
        return;
      }
    }
  }

  void comment() {
    pos_ += 4;
    const std::string_view body = until("-->", "unterminated comment");
    if (body.find("--") != std::string_view::npos) fail("'--' inside a comment");
  }

  std::string name() {
    if (at_end() || !is_name_start(peek())) fail("expected a name");
    const std::size_t start = pos_;
    while (!at_end() && is_name_char(peek())) ++pos_;
    return std::string(doc_.substr(start, pos_ - start));
  }

  // Decodes the entity starting at '&' and appends it.
  void entity(std::string& out) {
    ++pos_;
    const std::size_t semicolon = doc_.find(';', pos_);
    if (semicolon == std::string_view::npos || semicolon - pos_ > 12) fail("unterminated entity reference");
    const std::string_view ref = doc_.substr(pos_, semicolon - pos_);
    if (ref == "amp")
      out += '&';
    else if (ref == "lt")
      out += '<';
    else if (ref == "gt")
      out += '>';
    else if (ref == "quot")
      out += '"';
    else if (ref == "apos")
      out += '\'';
    else if (ref.size() >= 2 && ref[0] == '#') {
      const bool hex = ref[1] == 'x';
      const std::string_view digits = ref.substr(hex ? 2 : 1);
      unsigned long cp = 0;
      const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), cp, hex ? 16 : 10);
      if (digits.empty() || ec != std::errc() || end != digits.data() + digits.size() || cp == 0 ||
          cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF))
        fail("bad character reference '&" + std::string(ref) + ";'");
      append_utf8(out, cp);
    } else {
      fail("unknown entity '&" + std::string(ref) + ";'");
    }
    pos_ = semicolon + 1;
  }

  std::string attribute_value() {
    if (at_end() || (peek() != '"' && peek() != '\'')) fail("attribute value must be quoted with ' or \"");
    const char quote = peek();
    ++pos_;
    std::string value;
    for (;;) {
      if (at_end()) fail("unterminated attribute value");
      const char c = peek();
      if (c == quote) break;
      if (c == '<') fail("'<' inside an attribute value");
      if (c == '&') {
        entity(value);
      } else {
        // Attribute-value normalisation: each whitespace character becomes a space.
        value += is_space(c) ? ' ' : c;
        ++pos_;
      }
    }
    ++pos_;
    return value;
  }

  Element element() {
    Element e;
    e.line = line_here();
    expect("<");
    e.name = name();
    for (;;) {
      const std::size_t before = pos_;
      skip_space();
      if (at_end()) fail("unterminated start tag <" + e.name + ">");
      if (starts_with("/>")) {
        pos_ += 2;
        return e;
      }
      if (peek() == '>') {
        ++pos_;
        break;
      }
      if (pos_ == before) fail("expected whitespace before an attribute in <" + e.name + ">");
      std::string key = name();
      skip_space();
      expect("=");
      skip_space();
      std::string value = attribute_value();
      if (e.attribute(key)) fail("duplicate attribute '" + key + "' in <" + e.name + ">");
      e.attributes.emplace_back(std::move(key), std::move(value));
    }
    // Content up to the matching end tag.
    for (;;) {
      if (at_end()) fail("missing end tag </" + e.name + ">");
      if (starts_with("</")) {
        pos_ += 2;
        const std::string end_name = name();
        skip_space();
        expect(">");
        if (end_name != e.name) fail("end tag </" + end_name + "> does not match <" + e.name + ">");
        return e;
      }
      if (starts_with("<!--")) {
        comment();
      } else if (starts_with("<![CDATA[")) {
        pos_ += 9;
        e.text += until("]]>", "unterminated CDATA section");
      } else if (starts_with("<?")) {
        pos_ += 2;
        until("?>", "unterminated processing instruction");
      } else if (peek() == '<') {
        e.children.push_back(element());
      } else if (peek() == '&') {
        entity(e.text);
      } else {
        e.text += peek();
        ++pos_;
      }
    }
  }

  std::string_view doc_;
  std::size_t pos_ = 0;
  std::size_t line_pos_ = 0;
  int line_ = 1;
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

Element parse(std::string_view document) { return Parser(document).document(); }

}  // namespace sscm::importer::xml
