// modelDescription.xml reading: a hand-written description exercising the XML features FMI
// files use (prolog, comments, both quote styles, entities and character references), the
// FMI defaults, the errors a broken file must give (one line, with a line number), and the
// refusals of hostile input: malformed or truncated XML, nesting beyond the depth limit, an
// oversize document, external entities and DTDs (never fetched), entity bombs (never expanded)
// and bytes that are not UTF-8.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>

#include "coupling/importer/model_description.hpp"
#include "coupling/importer/xml.hpp"

namespace sscm::importer::test {
namespace {

const char* const description_xml = R"(<?xml version="1.0" encoding="UTF-8"?>
<!-- a hand-written description; comments may hold <tags> & such -->
<fmiModelDescription fmiVersion="2.0" modelName='rve &amp; friends'
  guid="{12345678-9abc-def0-1234-56789abcdef0}"
  description="stress &lt; strength &gt; zero, &quot;quoted&quot; &apos;too&apos; &#65;&#x42;&#233;"
  generationTool='sscm'>
  <CoSimulation modelIdentifier="sscm_rve" canHandleVariableCommunicationStepSize="true"
    canGetAndSetFMUstate="true" canSerializeFMUstate="true"
    canNotUseMemoryManagementFunctions="true" needsExecutionTool="false"/>
  <UnitDefinitions><Unit name="MPa"/></UnitDefinitions>
  <DefaultExperiment startTime="0.0" stopTime="+10" stepSize="0.5"/>
  <ModelVariables>
    <!-- 1 --><ScalarVariable name="C_m_per_MPa" valueReference="2" causality="parameter"
      variability="fixed" initial="exact" description='compaction coefficient'>
      <Real start="1e-4" unit="1/MPa" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="eps_zz" valueReference="100" causality="input">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="broken_grains" valueReference="206" causality="output" variability="discrete"
      initial="calculated"><Integer/></ScalarVariable>
    <ScalarVariable name="seed" valueReference="7" causality="parameter" variability="fixed">
      <Integer start="-3" min="-10" max="10"/></ScalarVariable>
    <ScalarVariable name="flag" valueReference="8" causality="parameter" variability="tunable">
      <Boolean start="true"/></ScalarVariable>
    <ScalarVariable name="label" valueReference="9" causality="local"><String start="a&lt;b"/></ScalarVariable>
    <ScalarVariable name="internal" valueReference="10"><Real/></ScalarVariable>
  </ModelVariables>
  <ModelStructure><Outputs><Unknown index="3"/></Outputs></ModelStructure>
</fmiModelDescription>
)";

TEST(ModelDescription, ParsesHandWrittenDescription) {
  const ModelDescription md = ModelDescription::parse(description_xml);
  EXPECT_EQ(md.fmi_version, "2.0");
  EXPECT_EQ(md.model_name, "rve & friends");
  EXPECT_EQ(md.guid, "{12345678-9abc-def0-1234-56789abcdef0}");
  EXPECT_EQ(md.description, "stress < strength > zero, \"quoted\" 'too' AB\xC3\xA9");
  EXPECT_EQ(md.generation_tool, "sscm");
  EXPECT_FALSE(md.has_model_exchange);
  ASSERT_TRUE(md.co_simulation);
  EXPECT_EQ(md.co_simulation->model_identifier, "sscm_rve");
  EXPECT_TRUE(md.co_simulation->can_handle_variable_communication_step_size);
  EXPECT_TRUE(md.co_simulation->can_get_and_set_fmu_state);
  EXPECT_TRUE(md.co_simulation->can_serialize_fmu_state);
  EXPECT_TRUE(md.co_simulation->can_not_use_memory_management_functions);
  EXPECT_FALSE(md.co_simulation->provides_directional_derivative);
  EXPECT_EQ(md.default_experiment.start_time, 0.0);
  EXPECT_EQ(md.default_experiment.stop_time, 10.0);
  EXPECT_EQ(md.default_experiment.step_size, 0.5);
  EXPECT_FALSE(md.default_experiment.tolerance);

  ASSERT_EQ(md.variables.size(), 7u);
  const ScalarVariable& c = md.variable("C_m_per_MPa");
  EXPECT_EQ(c.value_reference, 2u);
  EXPECT_EQ(c.index, 1);
  EXPECT_EQ(c.causality, Causality::parameter);
  EXPECT_EQ(c.variability, Variability::fixed);
  EXPECT_EQ(c.initial, Initial::exact);
  EXPECT_EQ(c.type, VariableType::real);
  EXPECT_EQ(c.start_value(), 1e-4);
  EXPECT_EQ(c.unit, "1/MPa");
  EXPECT_EQ(c.min, 0.0);
  EXPECT_FALSE(c.max);
  EXPECT_EQ(c.description, "compaction coefficient");

  const ScalarVariable& bg = md.variable("broken_grains");
  EXPECT_EQ(bg.type, VariableType::integer);
  EXPECT_EQ(bg.causality, Causality::output);
  EXPECT_EQ(bg.initial, Initial::calculated);
  EXPECT_FALSE(bg.start);
  EXPECT_EQ(bg.index, 3);

  EXPECT_EQ(md.variable("seed").start_value(), -3.0);
  EXPECT_EQ(md.variable("seed").max, 10.0);
  EXPECT_EQ(md.variable("flag").type, VariableType::boolean);
  EXPECT_EQ(md.variable("flag").start_value(), 1.0);
  EXPECT_EQ(md.variable("flag").variability, Variability::tunable);
  EXPECT_EQ(*md.variable("label").start, "a<b");
  EXPECT_FALSE(md.variable("label").start_value());
  // FMI defaults when the attributes are absent.
  const ScalarVariable& internal = md.variable("internal");
  EXPECT_EQ(internal.causality, Causality::local);
  EXPECT_EQ(internal.variability, Variability::continuous);
  EXPECT_EQ(internal.initial, Initial::unspecified);
  EXPECT_EQ(md.variable("eps_zz").causality, Causality::input);

  EXPECT_EQ(md.find("nope"), nullptr);
  EXPECT_THROW(md.variable("nope"), FmuError);
  EXPECT_EQ(md.names_with(Causality::parameter), (std::vector<std::string>{"C_m_per_MPa", "seed", "flag"}));
}

TEST(Xml, TreeTextCdataAndWhitespace) {
  const xml::Element root = xml::parse(
      "\xEF\xBB\xBF<?xml version='1.0'?>\n<!DOCTYPE a>\n<a x = 'one\ttwo'>t1<!-- c "
      "--><b/>&amp;<![CDATA[<raw>&amp;]]>"
      "<?pi data?><c k=\"v\">in</c ></a>\n<!-- trailing -->\n");
  EXPECT_EQ(root.name, "a");
  EXPECT_EQ(*root.attribute("x"), "one two");  // attribute-value normalisation
  EXPECT_EQ(root.text, "t1&<raw>&amp;");
  ASSERT_EQ(root.children.size(), 2u);
  EXPECT_EQ(root.children[0].name, "b");
  EXPECT_EQ(root.child("c")->text, "in");
  EXPECT_EQ(*root.child("c")->attribute("k"), "v");
  EXPECT_EQ(root.child("c")->line, 3);
  EXPECT_EQ(root.child("d"), nullptr);
}

// Parsing `text` throws ModelDescriptionError whose message is one line containing `needle`;
// returns the message.
std::string expect_error(const std::string& text, const std::string& needle) {
  try {
    ModelDescription::parse(text);
    ADD_FAILURE() << "no error for:\n" << text.substr(0, 500);
  } catch (const ModelDescriptionError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(needle), std::string::npos) << "message: " << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << "not one line: " << message;
    EXPECT_FALSE(message.empty());
    return message;
  }
  return {};
}

const std::string head = "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"m\" guid=\"g\">\n";

// The wording is libxml2's (2.9); the line number is where it found the error.
TEST(Xml, MalformedDocumentsGiveLineNumbers) {
  expect_error("<a><b></a>", "XML line 1: Opening and ending tag mismatch: b line 1 and a");
  expect_error("<a>\n\n<b x=1/></a>", "XML line 3: AttValue: \" or ' expected");
  expect_error("<a x='1' x='2'/>", "Attribute x redefined");
  expect_error("<a>&nbsp;</a>", "Entity 'nbsp' not defined");
  expect_error("<a>&#xD800;</a>", "xmlParseCharRef: invalid xmlChar value 55296");
  expect_error("<a><!-- never closed </a>", "Comment not terminated");
  expect_error("<a/><b/>", "Extra content at the end of the document");
  expect_error("<a x='<'/>", "Unescaped '<' not allowed in attributes values");
  expect_error("<a>", "Premature end of data in tag a line 1");
  expect_error("", "XML: the document is empty");
  expect_error("<a x='1'y='2'/>", "attributes construct error");
}

// Broken documents of other kinds: a description cut short, text that is not XML, a NUL byte
// inside, a second prolog, markup in the wrong place. Each is one line, never a crash.
TEST(Xml, MalformedDocumentsAreRefusedWithOneLine) {
  const std::string full = description_xml;
  for (const std::size_t cut : {std::size_t{10}, full.size() / 3, full.size() / 2, full.size() - 3})
    expect_error(full.substr(0, cut), "XML line ");
  expect_error("this is not XML at all", "XML line 1: Start tag expected");
  expect_error(std::string("<a>one\0two</a>", 14), "XML line 1: ");
  expect_error("<a/>\n<?xml version='1.0'?>", "XML line 2: ");
  expect_error("<a><![CDATA[never closed</a>", "XML line 1: ");
  expect_error("<a></a><!DOCTYPE a>", "XML line 1: ");
  expect_error("<1a/>", "XML line 1: ");
}

// Nesting: max_element_depth levels parse, one more is refused while the tree is converted
// (naming the element, its line and the limit), and a very deep document is refused by libxml2
// itself (it stops at 256 levels without XML_PARSE_HUGE) before any deep recursion can happen.
std::string nested(int depth) {
  std::string s;
  for (int k = 0; k < depth; ++k) s += "<e>\n";
  for (int k = 0; k < depth; ++k) s += "</e>";
  return s;
}

TEST(Xml, TooDeepNestingIsRefused) {
  xml::Element deepest = xml::parse(nested(xml::max_element_depth));
  for (int k = 1; k < xml::max_element_depth; ++k) {
    ASSERT_EQ(deepest.children.size(), 1u);
    deepest = xml::Element(deepest.children.front());
  }
  EXPECT_TRUE(deepest.children.empty());
  EXPECT_EQ(deepest.line, xml::max_element_depth);

  const int one_more = xml::max_element_depth + 1;
  expect_error(nested(one_more), "XML line " + std::to_string(one_more) + ": <e> is nested " +
                                     std::to_string(one_more) + " elements deep; at most " +
                                     std::to_string(xml::max_element_depth) + " are allowed");
  expect_error(nested(100000), "Excessive depth in document");
}

// Size: a document one byte over max_document_bytes is refused before libxml2 sees it, from
// memory and from a file (the file is not even read); one exactly at the limit, made of many
// small elements as a large description is, parses.
TEST(Xml, OversizeDocumentIsRefusedBeforeParsing) {
  const std::string open = "<a>", item = "<b>" + std::string(1000, 'x') + "</b>\n", close = "</a>";
  const std::size_t items = (xml::max_document_bytes - open.size() - close.size()) / item.size();
  std::string at_limit = open;
  at_limit.reserve(xml::max_document_bytes + 1);
  for (std::size_t k = 0; k < items; ++k) at_limit += item;
  at_limit += std::string(xml::max_document_bytes - at_limit.size() - close.size(), ' ') + close;
  ASSERT_EQ(at_limit.size(), xml::max_document_bytes);
  EXPECT_EQ(xml::parse(at_limit).children.size(), items);

  const std::string limit = std::to_string(xml::max_document_bytes);
  at_limit += ' ';
  expect_error(at_limit, "XML: the document has " + std::to_string(xml::max_document_bytes + 1) +
                             " bytes; at most " + limit + " are allowed");

  const std::filesystem::path file =
      std::filesystem::temp_directory_path() / ("sscm_oversize_" + std::to_string(::getpid()) + ".xml");
  std::ofstream(file, std::ios::binary) << at_limit;
  try {
    ModelDescription::from_file(file);
    ADD_FAILURE() << "an oversize file was accepted";
  } catch (const ModelDescriptionError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(file.string() + ": XML: the document has"), std::string::npos) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
  std::filesystem::remove(file);
}

// A folder of its own per test process (ctest runs the tests of this file in parallel).
std::filesystem::path scratch_folder(const std::string& name) {
  const std::filesystem::path d =
      std::filesystem::temp_directory_path() / ("sscm_xml_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  return d;
}

// External content is never fetched and entities are never expanded. The files below exist and
// hold a marker. An entity declaration stops the parse before the entity is resolved; an
// external DTD is never read: had it been, its declaration of `leak` would have been refused as
// a declaration, and the message names the undeclared reference instead. Every attempt is
// refused with one line that does not contain the marker.
TEST(Xml, ExternalEntitiesAndDtdsAreNeitherFetchedNorExpanded) {
  const std::filesystem::path d = scratch_folder("external");
  const std::string marker = "SECRET-MARKER-7f3a";
  std::ofstream(d / "secret.txt") << marker;
  std::ofstream(d / "leak.dtd") << "<!ENTITY leak \"" << marker << "\">\n";
  std::ofstream(d / "params.dtd") << "<!ENTITY leak \"" << marker << "\">\n";
  const std::string secret_uri = "file://" + (d / "secret.txt").string();
  const std::string dtd_uri = "file://" + (d / "leak.dtd").string();
  const std::string params_uri = "file://" + (d / "params.dtd").string();

  // An external general entity, used in an attribute and in text.
  for (const std::string& use : {std::string("<a x='&xxe;'/>"), std::string("<a>&xxe;</a>")}) {
    const std::string m =
        expect_error("<!DOCTYPE a [\n<!ENTITY xxe SYSTEM \"" + secret_uri + "\">\n]>\n" + use,
                     "XML line 2: declaration of entity 'xxe' refused");
    EXPECT_EQ(m.find(marker), std::string::npos) << m;
  }
  // An external parameter entity, the usual way to pull in a remote DTD fragment.
  expect_error("<!DOCTYPE a [<!ENTITY % p SYSTEM \"" + params_uri + "\"> %p;]><a>&leak;</a>",
               "declaration of entity '%p' refused");
  // An unparsed (NDATA) entity.
  expect_error("<!DOCTYPE a [<!NOTATION gif SYSTEM \"image/gif\"><!ENTITY u SYSTEM \"" + secret_uri +
                   "\" NDATA gif>]><a/>",
               "declaration of entity 'u' refused");
  // An external DTD (file and network): never loaded, so `leak` stays undeclared and its
  // reference is refused.
  for (const std::string& uri : {dtd_uri, std::string("http://127.0.0.1:9/leak.dtd")}) {
    for (const std::string& use : {std::string("<b>&leak;</b>"), std::string("<b x='&leak;'/>")}) {
      const std::string m = expect_error("<!DOCTYPE a SYSTEM \"" + uri + "\">\n<a>\n" + use + "</a>",
                                         "XML line 3: reference to entity '&leak;' refused");
      EXPECT_EQ(m.find(marker), std::string::npos) << m;
    }
  }
  // A DOCTYPE naming an external DTD is otherwise harmless: the document parses without it.
  const xml::Element root = xml::parse("<!DOCTYPE a SYSTEM \"" + dtd_uri + "\"><a x='1'>t</a>");
  EXPECT_EQ(root.text, "t");
  EXPECT_EQ(root.attributes.size(), 1u);  // no attribute defaults from the DTD
  std::filesystem::remove_all(d);
}

// "Billion laughs": ten entities each ten times the previous (10^9 "lol"s, some GB if expanded),
// and the quadratic variant (one 100 kB entity referenced 10^4 times). Both are refused at the
// first declaration, before any reference is read: the parse returns in microseconds; the 5 s
// bound only catches an expansion, which would take far longer or run out of memory.
TEST(Xml, EntityBombsAreRefusedWithoutExpansion) {
  std::string laughs = "<?xml version=\"1.0\"?>\n<!DOCTYPE lolz [\n<!ENTITY lol \"lol\">\n";
  for (int k = 1; k <= 9; ++k) {
    laughs += "<!ENTITY lol" + std::to_string(k) + " \"";
    for (int j = 0; j < 10; ++j) laughs += "&lol" + (k == 1 ? std::string() : std::to_string(k - 1)) + ";";
    laughs += "\">\n";
  }
  laughs += "]>\n<lolz a=\"&lol9;\">&lol9;</lolz>\n";
  std::string quadratic = "<!DOCTYPE q [<!ENTITY big \"" + std::string(100000, 'x') + "\">]><q>";
  for (int k = 0; k < 10000; ++k) quadratic += "&big;";
  quadratic += "</q>";

  for (const auto& [document, entity] :
       {std::pair{laughs, std::string("'lol'")}, std::pair{quadratic, std::string("'big'")}}) {
    const auto start = std::chrono::steady_clock::now();
    expect_error(document, "declaration of entity " + entity + " refused");
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 5.0);
  }
}

// Bytes that are not UTF-8 (the default without an encoding declaration, and what FMI 2.0
// requires): stray continuation bytes, an overlong form, a truncated sequence, a lone
// surrogate's encoding, binary noise, and a declaration of an encoding that does not exist.
TEST(Xml, NonUtf8GarbageIsRefused) {
  for (const std::string& bad :
       {std::string("<a>\x80\x81</a>"), std::string("<a x='\xC0\xAF'/>"), std::string("<a>\xE2\x82</a>"),
        std::string("<a>\xED\xA0\x80</a>"), std::string("<a\xFF\xFE/>")})
    expect_error(bad, "XML line 1: ");
  // 4 kB of noise from a fixed linear congruential generator (reproducible), alone and inside
  // an element.
  std::string noise;
  std::uint32_t x = 12345;
  for (int k = 0; k < 4096; ++k) {
    x = 1664525u * x + 1013904223u;
    noise += static_cast<char>(x >> 24);
  }
  expect_error(noise, "XML");
  expect_error("<a>" + noise + "</a>", "XML line ");
  expect_error("<?xml version='1.0' encoding='x-no-such-encoding'?><a/>", "XML line 1: ");
}

TEST(ModelDescription, FmiRuleViolationsAreNamed) {
  expect_error("<fmiModelDescription fmiVersion=\"3.0\" modelName=\"m\" guid=\"g\"/>", "only FMI 2.0");
  expect_error("<fmiModelDescription fmiVersion=\"2.0\" guid=\"g\"/>", "modelName is missing");
  expect_error("<other fmiVersion=\"2.0\"/>", "<fmiModelDescription>");
  expect_error(head +
                   "<ModelVariables><ScalarVariable name=\"v\"><Real/></ScalarVariable></ModelVariables>"
                   "</fmiModelDescription>",
               "'v' has no valueReference");
  expect_error(
      head +
          "<ModelVariables>\n<ScalarVariable name=\"v\" valueReference=\"1\"><Real/></ScalarVariable>\n"
          "<ScalarVariable name=\"v\" valueReference=\"2\"><Real/></ScalarVariable></ModelVariables>"
          "</fmiModelDescription>",
      "two ScalarVariables are named 'v'");
  expect_error(head +
                   "<ModelVariables><ScalarVariable name=\"v\" valueReference=\"1\" causality=\"sideways\">"
                   "<Real/></ScalarVariable></ModelVariables></fmiModelDescription>",
               "unknown causality=\"sideways\"");
  expect_error(head +
                   "<ModelVariables><ScalarVariable name=\"v\" valueReference=\"-1\"><Real/></ScalarVariable>"
                   "</ModelVariables></fmiModelDescription>",
               "not an unsigned int");
  expect_error(head +
                   "<ModelVariables><ScalarVariable name=\"v\" valueReference=\"1\"><Real start=\"abc\"/>"
                   "</ScalarVariable></ModelVariables></fmiModelDescription>",
               "start=\"abc\" is not a number");
  expect_error(head +
                   "<ModelVariables><ScalarVariable name=\"v\" valueReference=\"1\"/></ModelVariables>"
                   "</fmiModelDescription>",
               "has no type element");
  expect_error(
      head + "<CoSimulation modelIdentifier=\"m\" canGetAndSetFMUstate=\"yes\"/></fmiModelDescription>",
      "canGetAndSetFMUstate=\"yes\" is not a boolean");
}

}  // namespace
}  // namespace sscm::importer::test
