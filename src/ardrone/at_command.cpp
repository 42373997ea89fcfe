#include "quadtrack/ardrone/at_command.hpp"

namespace quadtrack::ardrone {

std::string_view to_string(AtCommandType type) {
  switch (type) {
    case AtCommandType::kRef:
      return "REF";
    case AtCommandType::kPcmd:
      return "PCMD";
    case AtCommandType::kPcmdMag:
      return "PCMD_MAG";
    case AtCommandType::kFtrim:
      return "FTRIM";
    case AtCommandType::kCalib:
      return "CALIB";
    case AtCommandType::kConfig:
      return "CONFIG";
    case AtCommandType::kConfigIds:
      return "CONFIG_IDS";
    case AtCommandType::kComwdg:
      return "COMWDG";
    case AtCommandType::kCtrl:
      return "CTRL";
    case AtCommandType::kOther:
      break;
  }
  return "OTHER";
}

}  // namespace quadtrack::ardrone
