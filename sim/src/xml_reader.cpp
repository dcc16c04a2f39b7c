#include "xml_reader.hpp"

#include <cstdint>

namespace interplay::sim {

std::optional<std::string> XmlElement::attr(const std::string& key) const {
  for (const auto& [k, v] : attributes)
    if (k == key) return v;
  return std::nullopt;
}

namespace {

class Parser {
 public:
  Parser(const std::string& text, const std::string& file, const XmlLimits& limits) : s_(text), file_(file), lim_(limits) {}

  XmlElement document() {
    if (s_.size() > lim_.max_bytes) fail("the file is larger than " + std::to_string(lim_.max_bytes >> 20) + " MiB (the reader's limit)");
    if (s_.compare(0, 3, "\xEF\xBB\xBF") == 0) pos_ = 3;  // a UTF-8 byte-order mark
    skip_misc();
    if (pos_ >= s_.size() || s_[pos_] != '<') fail("expected an XML element");
    XmlElement root = element(1);
    skip_misc();
    if (pos_ < s_.size()) fail("expected the end of the file after the root element </" + root.name + ">");
    return root;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const { throw ConfigError({file_, line_, ""}, what); }

  bool starts(const char* lit) const { return s_.compare(pos_, std::char_traits<char>::length(lit), lit) == 0; }

  void advance(std::size_t n) {
    for (std::size_t i = 0; i < n && pos_ < s_.size(); ++i)
      if (s_[pos_++] == '\n') ++line_;
  }

  void skip_space() {
    while (pos_ < s_.size() && (s_[pos_] == ' ' || s_[pos_] == '\t' || s_[pos_] == '\r' || s_[pos_] == '\n')) advance(1);
  }

  void skip_until(const char* end, const char* what) {
    const std::size_t at = s_.find(end, pos_);
    if (at == std::string::npos) fail("unterminated " + std::string(what));
    advance(at - pos_ + std::char_traits<char>::length(end));
  }

  // Whitespace, comments and processing instructions (the prolog) between elements.
  void skip_misc() {
    for (;;) {
      skip_space();
      if (starts("<!--")) skip_until("-->", "comment");
      else if (starts("<?")) skip_until("?>", "processing instruction");
      else if (starts("<!DOCTYPE") || starts("<!ENTITY")) fail("a document type declaration: not accepted (SUMO's files have none)");
      else return;
    }
  }

  static bool name_char(char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-' || c == '.' ||
           c == ':' || (static_cast<unsigned char>(c) >= 0x80);
  }

  std::string name() {
    const std::size_t b = pos_;
    while (pos_ < s_.size() && name_char(s_[pos_])) ++pos_;
    if (pos_ == b) fail(pos_ < s_.size() ? std::string("unexpected character '") + s_[pos_] + "': expected a name" : "unexpected end of file: expected a name");
    return s_.substr(b, pos_ - b);
  }

  static void put_utf8(std::string& o, std::uint32_t c) {
    if (c < 0x80) {
      o += static_cast<char>(c);
    } else if (c < 0x800) {
      o += static_cast<char>(0xC0 | (c >> 6));
      o += static_cast<char>(0x80 | (c & 0x3F));
    } else if (c < 0x10000) {
      o += static_cast<char>(0xE0 | (c >> 12));
      o += static_cast<char>(0x80 | ((c >> 6) & 0x3F));
      o += static_cast<char>(0x80 | (c & 0x3F));
    } else {
      o += static_cast<char>(0xF0 | (c >> 18));
      o += static_cast<char>(0x80 | ((c >> 12) & 0x3F));
      o += static_cast<char>(0x80 | ((c >> 6) & 0x3F));
      o += static_cast<char>(0x80 | (c & 0x3F));
    }
  }

  std::string value() {
    if (pos_ >= s_.size() || (s_[pos_] != '"' && s_[pos_] != '\'')) fail("expected a quoted attribute value");
    const char q = s_[pos_];
    advance(1);
    std::string o;
    for (;;) {
      if (pos_ >= s_.size()) fail("unterminated attribute value");
      const char c = s_[pos_];
      if (c == q) {
        advance(1);
        return o;
      }
      if (c == '<') fail("'<' inside an attribute value");
      if (c != '&') {
        o += c;
        advance(1);
        continue;
      }
      const std::size_t semi = s_.find(';', pos_);
      if (semi == std::string::npos || semi - pos_ > 12) fail("an '&' that starts no entity reference");
      const std::string ent = s_.substr(pos_ + 1, semi - pos_ - 1);
      if (ent == "amp") o += '&';
      else if (ent == "lt") o += '<';
      else if (ent == "gt") o += '>';
      else if (ent == "quot") o += '"';
      else if (ent == "apos") o += '\'';
      else if (ent.size() > 1 && ent[0] == '#') {
        const bool hex = ent[1] == 'x';
        std::uint32_t c2 = 0;
        const std::string digits = ent.substr(hex ? 2 : 1);
        if (digits.empty() || digits.size() > 8) fail("a bad character reference &" + ent + ";");
        for (char d : digits) {
          const int v = d >= '0' && d <= '9' ? d - '0' : hex && d >= 'a' && d <= 'f' ? d - 'a' + 10 : hex && d >= 'A' && d <= 'F' ? d - 'A' + 10 : -1;
          if (v < 0) fail("a bad character reference &" + ent + ";");
          c2 = c2 * (hex ? 16 : 10) + static_cast<std::uint32_t>(v);
        }
        if (c2 == 0 || c2 > 0x10FFFF || (c2 >= 0xD800 && c2 <= 0xDFFF)) fail("a character reference &" + ent + "; to no character");
        put_utf8(o, c2);
      } else {
        fail("an unknown entity &" + ent + "; (only &amp; &lt; &gt; &quot; &apos; and character references)");
      }
      advance(semi - pos_ + 1);
    }
  }

  XmlElement element(int depth) {
    if (depth > lim_.max_depth) fail("elements nested deeper than " + std::to_string(lim_.max_depth) + " (the reader's limit)");
    if (++elements_ > lim_.max_elements) fail("more than " + std::to_string(lim_.max_elements) + " elements (the reader's limit)");
    XmlElement e;
    e.line = line_;
    advance(1);  // '<'
    e.name = name();
    for (;;) {
      const std::size_t before = pos_;
      skip_space();
      if (pos_ >= s_.size()) fail("unexpected end of file inside <" + e.name + ">");
      if (starts("/>")) {
        advance(2);
        return e;
      }
      if (s_[pos_] == '>') {
        advance(1);
        break;
      }
      if (pos_ == before) fail("expected whitespace between the attributes of <" + e.name + ">");
      std::string k = name();
      skip_space();
      if (pos_ >= s_.size() || s_[pos_] != '=') fail("attribute " + k + " of <" + e.name + ">: expected '='");
      advance(1);
      skip_space();
      std::string v = value();
      if (e.attr(k)) fail("attribute " + k + " given twice in <" + e.name + ">");
      if (e.attributes.size() >= lim_.max_attributes) fail("<" + e.name + "> has more than " + std::to_string(lim_.max_attributes) + " attributes");
      e.attributes.emplace_back(std::move(k), std::move(v));
    }
    // Content: child elements, comments and text (SUMO's files hold no text; it is skipped).
    for (;;) {
      const std::size_t lt = s_.find('<', pos_);
      if (lt == std::string::npos) fail("unexpected end of file: <" + e.name + "> (line " + std::to_string(e.line) + ") is not closed");
      advance(lt - pos_);
      if (starts("</")) {
        advance(2);
        const std::string closing = name();
        skip_space();
        if (pos_ >= s_.size() || s_[pos_] != '>') fail("expected '>' after </" + closing);
        advance(1);
        if (closing != e.name) fail("</" + closing + "> closes <" + e.name + "> (line " + std::to_string(e.line) + ")");
        return e;
      }
      if (starts("<!--")) skip_until("-->", "comment");
      else if (starts("<![CDATA[")) skip_until("]]>", "CDATA section");
      else if (starts("<?")) skip_until("?>", "processing instruction");
      else if (starts("<!")) fail("a declaration inside <" + e.name + ">: not accepted");
      else e.children.push_back(element(depth + 1));
    }
  }

  const std::string& s_;
  const std::string& file_;
  XmlLimits lim_;
  std::size_t pos_ = 0;
  int line_ = 1;
  std::size_t elements_ = 0;
};

}  // namespace

XmlElement parse_xml(const std::string& text, const std::string& file, const XmlLimits& limits) {
  return Parser(text, file, limits).document();
}

}  // namespace interplay::sim
