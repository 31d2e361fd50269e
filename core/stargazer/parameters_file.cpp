#include "zenith/stargazer/parameters_file.hpp"

#include "io/yaml_util.hpp"
#include "zenith/io/files.hpp"

namespace zenith::stargazer {

std::map<std::string, std::string> LoadParameters(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::Load(ReadFile(path));
  } catch (const YAML::Exception& e) {
    throw InputError(path + ":" + std::to_string(e.mark.line + 1) + ": not valid YAML (" + e.msg +
                     ")");
  }
  if (!root.IsMap()) throw InputError(path + ": expected a mapping with format and parameters");
  const YAML::Node format = yaml::Required(path, root, "format");
  if (!format.IsScalar() || format.Scalar() != kParametersFormat)
    yaml::Fail(path, format, "format", std::string("'") + kParametersFormat + "'");
  const YAML::Node values = yaml::Required(path, root, "parameters");
  if (!values.IsMap()) yaml::Fail(path, values, "parameters", "a mapping of name: value");
  std::map<std::string, std::string> out;
  for (const auto& entry : values) {
    const std::string name = yaml::KeyName(path, entry.first);
    if (!entry.second.IsScalar()) yaml::Fail(path, entry.second, name, "a value");
    out[name] = entry.second.Scalar();
  }
  return out;
}

void SaveParameters(const std::string& path, const std::map<std::string, std::string>& values) {
  YAML::Emitter out;
  out << YAML::BeginMap << YAML::Key << "format" << YAML::Value << kParametersFormat;
  out << YAML::Key << "parameters" << YAML::Value << YAML::BeginMap;
  for (const auto& [name, value] : values)
    out << YAML::Key << name << YAML::Value << YAML::DoubleQuoted << value;
  out << YAML::EndMap << YAML::EndMap;
  WriteFileAtomic(path, std::string(out.c_str()) + "\n");
}

}  // namespace zenith::stargazer
