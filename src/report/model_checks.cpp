// The report's paragraphs on how far to trust the model: validation on a held-out log and the
// friction model choice (report_internal.hpp).
#include <string>

#include "report_internal.hpp"

namespace motortune::report::detail {

std::string validation_paragraph(const nlohmann::json& md, const std::string& output_unit) {
  const nlohmann::json& v = at(md, "validation");
  if (!v.is_object()) return "";
  std::string unit = " ";  // (appended: gcc 12 warns falsely on " " + string, -Wrestrict)
  unit += escape(output_unit);
  if (!v.contains("prediction_rmse"))  // (a model.json from before the open-loop validation)
    return "Validation (held-out log): " + num(jnum(v, "nrmse_fit_percent"), 4) + " % fit, RMSE " +
           num(jnum(v, "rmse")) + unit + ", with the initial states refitted per segment.";
  const double horizon = jnum(v, "horizon");
  const nlohmann::json& verdict = at(v, "verdict");
  return "Validation (held-out log): open-loop prediction RMSE <b>" + num(jnum(v, "prediction_rmse")) + unit +
         "</b> (" + num(jnum(v, "prediction_nrmse_percent"), 4) + " % fit) over " +
         (horizon > 0.0 ? num(horizon, 3) + " s" : std::string("each stretch")) + " from a state estimated on the first " +
         num(jnum(v, "state_window"), 3) + " s of each segment, nothing refitted; beside it the fit RMSE " +
         num(jnum(v, "fit_rmse")) + unit + " (" + num(jnum(v, "fit_nrmse_percent"), 4) +
         " %) with the states refitted per segment. Residual whiteness: Ljung–Box Q " + num(jnum(v, "ljung_box_q")) +
         " over " + num(jnum(v, "lags"), 10) + " lags, p = " + num(jnum(v, "p_value"), 3) + ", " +
         num(100.0 * jnum(v, "outside_fraction"), 3) + " % of the lags outside the noise band: <b>" +
         escape(verdict.is_string() ? verdict.get<std::string>() : "") + "</b>.";
}

std::string model_choice_paragraph(const json& md) {
  const json& c = at(md, "model_choice");
  if (!c.is_object()) return "";
  auto text = [](const json& j) { return j.is_string() ? escape(j.get<std::string>()) : std::string(); };
  std::string rows;
  for (const json& m : at(c, "candidates"))
    rows += (rows.empty() ? "" : "; ") + text(at(m, "friction")) + ": RMSE " + num(jnum(m, "rmse")) + ", BIC " +
            num(jnum(m, "bic"), 7) + (std::isfinite(jnum(m, "prediction_rmse"))
                                          ? ", prediction RMSE " + num(jnum(m, "prediction_rmse"))
                                          : std::string());
  return "Friction model: <b>" + text(at(c, "chosen")) + "</b>, chosen by " +
         (text(at(c, "criterion")) == "validation" ? std::string("validation") : std::string("BIC")) +
         " among the nested candidates (" + rows + "): " + text(at(c, "reason")) + ".";
}

}  // namespace motortune::report::detail
