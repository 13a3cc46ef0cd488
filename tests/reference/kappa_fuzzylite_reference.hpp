// The aggressiveness fuzzy system (paper Table I; docs/model.md, "Aggressiveness") built through fuzzylite
// 6's own API: the independent oracle for tools/gen/fuzzy_mamdani.hpp (tests) and the bench's third
// contender. Host only: link fuzzylite (LGPL, exceptions, heap); the MF numbers and the rules are written
// here again from docs/model.md and the paper, not taken from our arrays.
#pragma once

#include <fl/Headers.h>

#include <string>

namespace hlad::reference {

struct FuzzyliteKappa {
  fl::Engine engine;
  fl::InputVariable* v = nullptr;
  fl::InputVariable* r = nullptr;
  fl::OutputVariable* kappa = nullptr;

  explicit FuzzyliteKappa(int resolution) {
    v = new fl::InputVariable("v", 0.0, 20.0);
    v->addTerm(new fl::ZShape("VS", 0.0, 5.0));
    v->addTerm(new fl::Triangle("S", 0.0, 5.0, 10.0));
    v->addTerm(new fl::Triangle("M", 5.0, 10.0, 15.0));
    v->addTerm(new fl::Triangle("L", 10.0, 15.0, 20.0));
    v->addTerm(new fl::Triangle("VL", 15.0, 20.0, 25.0));
    engine.addInputVariable(v);
    r = new fl::InputVariable("r", 0.0, 0.24);
    r->addTerm(new fl::ZShape("VS", 0.0, 0.06));
    r->addTerm(new fl::Triangle("S", 0.0, 0.06, 0.12));
    r->addTerm(new fl::Triangle("M", 0.06, 0.12, 0.18));
    r->addTerm(new fl::Triangle("L", 0.12, 0.18, 0.24));
    r->addTerm(new fl::Triangle("VL", 0.18, 0.24, 0.30));
    engine.addInputVariable(r);
    kappa = new fl::OutputVariable("kappa", 0.0, 1.0);
    kappa->addTerm(new fl::Triangle("C", 0.0, 0.0, 0.5));
    kappa->addTerm(new fl::Triangle("N", 0.25, 0.5, 0.75));
    kappa->addTerm(new fl::Triangle("A", 0.5, 1.0, 1.0));
    kappa->setAggregation(new fl::Maximum);
    kappa->setDefuzzifier(new fl::Centroid(resolution));
    kappa->setDefaultValue(fl::nan);
    engine.addOutputVariable(kappa);
    auto* rules = new fl::RuleBlock("table_I");
    rules->setConjunction(new fl::Minimum);
    rules->setDisjunction(new fl::Maximum);
    rules->setImplication(new fl::Minimum);
    rules->setActivation(new fl::General);
    // Paper Table I, row = velocity, column = yaw rate VS S M L VL.
    const char* table[5][6] = {{"VS", "C", "C", "C", "N", "N"},
                               {"S", "C", "C", "N", "N", "A"},
                               {"M", "C", "N", "N", "A", "A"},
                               {"L", "N", "N", "A", "A", "A"},
                               {"VL", "N", "A", "A", "A", "A"}};
    const char* r_terms[5] = {"VS", "S", "M", "L", "VL"};
    for (auto& row : table) {
      for (int j = 0; j < 5; ++j) {
        rules->addRule(fl::Rule::parse(
            std::string("if v is ") + row[0] + " and r is " + r_terms[j] + " then kappa is " + row[j + 1],
            &engine));
      }
    }
    engine.addRuleBlock(rules);
  }

  double operator()(double vv, double rr) {
    v->setValue(vv);
    r->setValue(rr);
    engine.process();
    return kappa->getValue();
  }
};

}  // namespace hlad::reference
