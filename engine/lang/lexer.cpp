#include "engine/lang/lexer.h"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <unordered_set>

namespace pneumo::lang {

bool isKeyword(const std::string& word) {
  static const std::unordered_set<std::string> keywords = {
      "algorithm", "and",         "annotation",   "block",     "break",     "class",
      "connect",   "connector",   "constant",     "constrainedby", "der",   "discrete",
      "each",      "else",        "elseif",       "elsewhen",  "encapsulated", "end",
      "enumeration", "equation",  "expandable",   "extends",   "external",  "false",
      "final",     "flow",        "for",          "function",  "if",        "import",
      "impure",    "in",          "initial",      "inner",     "input",     "loop",
      "model",     "not",         "operator",     "or",        "outer",     "output",
      "package",   "parameter",   "partial",      "protected", "public",    "pure",
      "record",    "redeclare",   "replaceable",  "return",    "stream",    "then",
      "true",      "type",        "when",         "while",     "within"};
  return keywords.count(word) != 0;
}

namespace {

class Lexer {
 public:
  explicit Lexer(const SourceFile& file) : file_(file), text_(file.text) {}

  std::vector<Token> run() {
    std::vector<Token> tokens;
    // A UTF-8 byte-order mark before the first token is allowed (and not a column).
    if (text_.compare(0, 3, "\xEF\xBB\xBF") == 0) pos_ = 3;
    for (;;) {
      skipSpaceAndComments();
      Token tok;
      tok.loc = here();
      if (pos_ >= text_.size()) {
        tok.kind = Tok::End;
        tokens.push_back(tok);
        return tokens;
      }
      lexOne(tok);
      tok.end = here();
      tokens.push_back(std::move(tok));
    }
  }

 private:
  SourceLoc here() const { return SourceLoc{&file_, line_, col_}; }
  char peek(std::size_t ahead = 0) const {
    return pos_ + ahead < text_.size() ? text_[pos_ + ahead] : '\0';
  }
  void advance() {
    if (text_[pos_] == '\n') {
      ++line_;
      col_ = 1;
    } else {
      ++col_;
    }
    ++pos_;
  }
  [[noreturn]] void fail(SourceLoc loc, const std::string& message) {
    throw ModelError(loc, message);
  }

  // Whitespace, // line comments and /* block comments */.
  void skipSpaceAndComments() {
    while (pos_ < text_.size()) {
      char c = peek();
      if (c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f') {
        advance();
      } else if (c == '/' && peek(1) == '/') {
        while (pos_ < text_.size() && peek() != '\n') advance();
      } else if (c == '/' && peek(1) == '*') {
        SourceLoc start = here();
        advance();
        advance();
        while (pos_ < text_.size() && !(peek() == '*' && peek(1) == '/')) advance();
        if (pos_ >= text_.size()) fail(start, "unterminated comment: add '*/'");
        advance();
        advance();
      } else {
        return;
      }
    }
  }

  void lexOne(Token& tok) {
    char c = peek();
    if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
      std::size_t start = pos_;
      while (std::isalnum(static_cast<unsigned char>(peek())) || peek() == '_') advance();
      tok.text = text_.substr(start, pos_ - start);
      tok.kind = isKeyword(tok.text) ? Tok::Keyword : Tok::Ident;
      return;
    }
    if (c == '\'') {
      lexQuotedIdent(tok);
      return;
    }
    if (std::isdigit(static_cast<unsigned char>(c)) ||
        (c == '.' && std::isdigit(static_cast<unsigned char>(peek(1))))) {
      lexNumber(tok);
      return;
    }
    if (c == '"') {
      lexString(tok);
      return;
    }
    lexOperator(tok);
  }

  void lexQuotedIdent(Token& tok) {
    SourceLoc start = here();
    advance();
    std::string name;
    while (pos_ < text_.size() && peek() != '\'' && peek() != '\n') {
      if (peek() == '\\') advance();
      name += peek();
      advance();
    }
    if (peek() != '\'') fail(start, "unterminated quoted identifier: add a closing \"'\"");
    advance();
    tok.kind = Tok::Ident;
    tok.text = "'" + name + "'";
  }

  void lexNumber(Token& tok) {
    std::size_t start = pos_;
    bool integer = true;
    while (std::isdigit(static_cast<unsigned char>(peek()))) advance();
    if (peek() == '.') {
      integer = false;
      advance();
      while (std::isdigit(static_cast<unsigned char>(peek()))) advance();
    }
    if (peek() == 'e' || peek() == 'E') {
      integer = false;
      advance();
      if (peek() == '+' || peek() == '-') advance();
      if (!std::isdigit(static_cast<unsigned char>(peek()))) {
        fail(here(), "malformed number: an exponent needs digits, as in 1e-3");
      }
      while (std::isdigit(static_cast<unsigned char>(peek()))) advance();
    }
    if (std::isalpha(static_cast<unsigned char>(peek())) || peek() == '_') {
      std::size_t stop = pos_;
      while (stop < text_.size() &&
             (std::isalnum(static_cast<unsigned char>(text_[stop])) || text_[stop] == '_')) {
        ++stop;
      }
      fail(tok.loc, "malformed number '" + text_.substr(start, stop - start) +
                        "': a name cannot start with a digit");
    }
    tok.kind = Tok::Number;
    tok.text = text_.substr(start, pos_ - start);
    tok.isInteger = integer;
    errno = 0;
    tok.number = std::strtod(tok.text.c_str(), nullptr);
    if (errno == ERANGE && std::abs(tok.number) > 1.0) {
      fail(tok.loc, "number '" + tok.text + "' is out of the range of a double");
    }
  }

  void lexString(Token& tok) {
    SourceLoc start = here();
    advance();
    std::string value;
    while (pos_ < text_.size() && peek() != '"') {
      if (peek() == '\\' && pos_ + 1 < text_.size()) {
        advance();
        char e = peek();
        value += e == 'n' ? '\n' : e == 't' ? '\t' : e;
        advance();
        continue;
      }
      value += peek();
      advance();
    }
    if (pos_ >= text_.size()) fail(start, "unterminated string: add a closing '\"'");
    advance();
    tok.kind = Tok::String;
    tok.text = std::move(value);
  }

  void lexOperator(Token& tok) {
    char c = peek();
    char n = peek(1);
    auto one = [&](Tok kind) {
      tok.kind = kind;
      tok.text = std::string(1, c);
      advance();
    };
    auto two = [&](Tok kind) {
      tok.kind = kind;
      tok.text = std::string{c, n};
      advance();
      advance();
    };
    switch (c) {
      case '(': return one(Tok::LParen);
      case ')': return one(Tok::RParen);
      case '[': return one(Tok::LBracket);
      case ']': return one(Tok::RBracket);
      case '{': return one(Tok::LBrace);
      case '}': return one(Tok::RBrace);
      case ',': return one(Tok::Comma);
      case ';': return one(Tok::Semicolon);
      case '+': return one(Tok::Plus);
      case '-': return one(Tok::Minus);
      case '*': return one(Tok::Star);
      case '/': return one(Tok::Slash);
      case '^': return one(Tok::Caret);
      case '.':
        if (n == '+' || n == '-' || n == '*' || n == '/' || n == '^') return two(Tok::ElemOp);
        return one(Tok::Dot);
      case ':':
        if (n == '=') return two(Tok::Assign);
        return one(Tok::Colon);
      case '=':
        if (n == '=') return two(Tok::EqEq);
        return one(Tok::Equals);
      case '<':
        if (n == '=') return two(Tok::LessEq);
        if (n == '>') return two(Tok::NotEq);
        return one(Tok::Less);
      case '>':
        if (n == '=') return two(Tok::GreaterEq);
        return one(Tok::Greater);
      default: break;
    }
    std::string shown = std::isprint(static_cast<unsigned char>(c))
                            ? std::string("'") + c + "'"
                            : "byte " + std::to_string(static_cast<unsigned char>(c));
    if (static_cast<unsigned char>(c) >= 0x80) {
      fail(here(), "unexpected non-ASCII character (" + shown +
                       ") in model text: names use ASCII letters, digits and '_' only; other text belongs in strings and comments");
    }
    fail(here(), "unexpected character " + shown + " in model text");
  }

  const SourceFile& file_;
  const std::string& text_;
  std::size_t pos_ = 0;
  std::uint32_t line_ = 1;
  std::uint32_t col_ = 1;
};

}  // namespace

std::vector<Token> tokenize(const SourceFile& file) { return Lexer(file).run(); }

}  // namespace pneumo::lang
