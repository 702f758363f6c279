// modelDescription.xml reading: a hand-written description exercising the XML features FMI
// files use (prolog, comments, both quote styles, entities and character references), the
// FMI defaults, and the errors a broken file must give (with a line number).
#include <gtest/gtest.h>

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

// Parsing `text` throws ModelDescriptionError whose message contains `needle`.
void expect_error(const std::string& text, const std::string& needle) {
  try {
    ModelDescription::parse(text);
    ADD_FAILURE() << "no error for:\n" << text;
  } catch (const ModelDescriptionError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << "message: " << e.what();
  }
}

const std::string head = "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"m\" guid=\"g\">\n";

TEST(Xml, MalformedDocumentsGiveLineNumbers) {
  expect_error("<a><b></a>", "end tag </a> does not match <b>");
  expect_error("<a>\n\n<b x=1/></a>", "line 3: attribute value must be quoted");
  expect_error("<a x='1' x='2'/>", "duplicate attribute 'x'");
  expect_error("<a>&nbsp;</a>", "unknown entity '&nbsp;'");
  expect_error("<a>&#xD800;</a>", "bad character reference");
  expect_error("<a><!-- never closed </a>", "unterminated comment");
  expect_error("<a/><b/>", "content after the root element");
  expect_error("<a x='<'/>", "'<' inside an attribute value");
  expect_error("<a>", "missing end tag </a>");
  expect_error("", "expected the root element");
  expect_error("<a x='1'y='2'/>", "expected whitespace");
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
