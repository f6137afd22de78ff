// The report's paragraphs on how far to trust the model: validation on a held-out log and the
// friction model choice (report_internal.hpp).
#include <string>

#include "report_internal.hpp"

namespace motortune::report::detail {

std::string validation_paragraph(const io::ModelSections& model, const std::string& output_unit) {
  if (!model.validation) return "";
  const ValidationFigures& v = model.validation->figures;
  std::string unit = " ";  // (appended: gcc 12 warns falsely on " " + string, -Wrestrict)
  unit += escape(output_unit);
  if (!model.validation->open_loop)  // (a model.json from before the open-loop validation)
    return "Validation (held-out log): " + num(v.fit.nrmse_fit_percent, 4) + " % fit, RMSE " + num(v.fit.rmse) + unit +
           ", with the initial states refitted per segment.";
  return "Validation (held-out log): open-loop prediction RMSE <b>" + num(v.prediction_rmse) + unit + "</b> (" +
         num(v.prediction_nrmse_percent, 4) + " % fit) over " +
         (v.horizon > 0.0 ? num(v.horizon, 3) + " s" : std::string("each stretch")) + " from a state estimated on the first " +
         num(v.state_window, 3) + " s of each segment, nothing refitted; beside it the fit RMSE " + num(v.fit.rmse) + unit +
         " (" + num(v.fit.nrmse_fit_percent, 4) + " %) with the states refitted per segment. Residual whiteness: Ljung–Box Q " +
         num(v.ljung_box_q) + " over " + num(v.lags, 10) + " lags, p = " + num(v.p_value, 3) + ", " +
         num(100.0 * v.outside_fraction, 3) + " % of the lags outside the noise band: <b>" + escape(v.verdict) + "</b>.";
}

std::string model_choice_paragraph(const io::ModelSections& model) {
  if (!model.model_choice) return "";
  const ModelChoice& c = *model.model_choice;
  std::string rows;
  for (const ModelCandidate& m : c.candidates)
    rows += (rows.empty() ? "" : "; ") + escape(to_string(m.friction)) + ": RMSE " + num(m.rmse) + ", BIC " + num(m.bic, 7) +
            (std::isfinite(m.prediction_rmse) ? ", prediction RMSE " + num(m.prediction_rmse) : std::string());
  return "Friction model: <b>" + escape(to_string(c.chosen)) + "</b>, chosen by " +
         (c.criterion == "validation" ? std::string("validation") : std::string("BIC")) + " among the nested candidates (" +
         rows + "): " + escape(c.reason) + ".";
}

}  // namespace motortune::report::detail
