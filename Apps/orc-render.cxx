// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
// orc-render: render a volume file to a PNG with vtkOctreeRayCaster.
//
// The reading, writing and camera work are VTK's; this file only turns options into a pipeline
// (reader -> vtkOctreeRayCaster -> vtkPNGWriter) and reports what the render did.

#include "orcProcessResources.h" // for the resident memory
#include "orcSampleClassifier.h" // for the instruction set
#include "orcTransferFunctionPresets.h"
#include "orcVolumeReader.h"
#include "vtkOctreeRayCaster.h"

#include "vtkCallbackCommand.h"
#include "vtkCamera.h"
#include "vtkCommand.h"
#include "vtkDataArray.h"
#include "vtkDemandDrivenPipeline.h"
#include "vtkExecutive.h"
#include "vtkFieldData.h"
#include "vtkImageData.h"
#include "vtkImageExtractComponents.h"
#include "vtkInformation.h"
#include "vtkCommunicator.h"
#include "vtkLogger.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkOutputWindow.h"
#include "vtkPNGWriter.h"
#include "vtkPointData.h"
#include "vtkSmartPointer.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkVolumeProperty.h"
#include "vtkXMLImageDataReader.h"
#include "vtkXMLImageDataWriter.h"
#include "vtk_jsoncpp.h"
#include "vtksys/SystemTools.hxx"

#if OCTREERAYCAST_USE_MPI
#include "orcBrickExchange.h" // for orc::RankStatistics::Names
#include "vtkMPIController.h"
#include "vtkPOctreeRayCaster.h"
#endif

#include <algorithm>
#include <array>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <numeric>
#include <sstream>
#include <string>
#include <vector>

namespace
{

const char* Usage = R"(usage: orc-render INPUT OUTPUT.png [options]

Render a volume by octree-classified ray casting (Yu, Li and Liu) and write a PNG.
INPUT is a .vti, .mha/.mhd, .nii/.nii.gz or legacy .vtk image, or a folder of DICOM files.

image and view (by default the volume is framed as vtkRenderer::ResetCamera frames it,
seen from +y with +z up: the front of a head whose +y is anterior; --azimuth 180 for the back):
  --size W H                  image size in pixels (512 512)
  --camera-position X Y Z     camera position, world units
  --focal-point X Y Z         focal point
  --view-up X Y Z             view up (0 0 1 when framing a volume)
  --view-angle DEG            vertical view angle (30)
  --parallel-scale S          parallel projection with this half height, world units
  --azimuth DEG               rotate the camera about the view up, around the focal point
  --elevation DEG             rotate the camera up, around the focal point
  --zoom F                    zoom in by F (divides the view angle or parallel scale)
  --background R G B          background colour, 0..1 (0 0 0)
  --png-alpha                 keep the alpha channel in the PNG (default: RGB over background)

transfer function:
  --preset NAME               ct-bone, ct-skin-bone, mri, ramp (default: ct-bone for data in
                              Hounsfield units, i.e. minimum below -500, else mri)
  --transfer-function FILE    a ParaView colour-map preset JSON (RGBPoints, opacity Points)
  --gradient-opacity FILE     opacity's factor of the gradient magnitude (scalar units per world
                              unit): ParaView piecewise-function JSON, [{"Points": [g, f, 0.5, 0, ...]}]
  --unit-distance U           scalar opacity unit distance, world units (1)
  --array NAME                point array to render (default: the active scalars)

lighting (a white headlight: colour = (Ka + Kd |n.l|) C + Ks |n.l|^P, n the field's normal):
  --shade                     light the samples
  --ambient KA                ambient coefficient (0.1, as vtkVolumeProperty)
  --diffuse KD                diffuse coefficient (0.7)
  --specular KS               specular coefficient (0.2)
  --specular-power P          specular power (10)

geometry (opaque surfaces ray traced with the volume, lit by the headlight as VTK lights a surface):
  --geometry FILE             polygonal data in world units: .vtp, .stl, .obj, .ply or legacy .vtk;
                              coloured by its unsigned char RGB(A) point or cell scalars, else white

ray casting:
  --sample-distance S         world distance between samples (half the smallest spacing)
  --leaf K                    octree leaf size in cells; 0 turns the octree off (8)
  --blend MODE                composite (default), maximum (or mip), minimum (or minip) or average:
                              compositing, or an intensity projection (the transfer function at the
                              ray's value); --blend-mode MODE is the same
  --preintegrate              integrate each step's interval whole from the scalars at its ends
                              (preintegrated classification) instead of sampling its middle
  --max-error E               render to an error bound instead of at one step: at most about E
                              per channel (0..1 scale), each octree leaf at its own step (replaces
                              --sample-distance for the composite blend)
  --no-early-termination      march every ray to its end
  --termination-opacity A     stop a ray once its opacity reaches A (0.998046875)
  --threads N                 worker threads (vtkSMPTools default)
  --segment-length N          pixels per task (256)
  --traversal hilbert|scanline  pixel order (hilbert)

several ranks (mpirun -np N orc-render ...):
  --schedule S                contiguous, interleaved, stealing (default), interleaved-stealing
  --brick B                   brick edge in cells for the distributed shared buffer (32)
  --cache-fraction F          each rank's cache of remote bricks, fraction of the volume (0.2)
  --host-sharing on|off       ranks on one host share their bricks in one MPI shared-memory
                              window, and fetch only bricks owned on other hosts (on)

output:
  --float-output FILE.vti     also write the float RGBA result of compositing
  --stats FILE.json           write what the render did (rays, samples, render_seconds, ...)
  --instruction-set NAME      run the SIMD classifier on NAME only (SSE4, AVX2, AVX3, ... as listed by
                              --help); default: the best this CPU runs
  --repeat N                  render N more times, warm (octree and tables kept), for timing:
                              their times go to "repeat_seconds" in the statistics
  --orbit N DEG               then N more frames, each with the camera turned DEG about the view up
                              (a camera path; the PNG is the last frame): "orbit_seconds" and, on
                              several ranks, what each frame moved ("orbit_bytes_received", ...)
  --help                      this text
)";

/**
 * Records the VTK errors raised by the pipeline, instead of VTK printing them over several lines, so
 * that orc-render ends with one line that says what went wrong: the first error is the cause (the
 * executive's "returned failure for request" that follows it is a consequence).
 */
struct ErrorObserver
{
  bool Failed = false;
  std::string First; // the first error's text, without VTK's file, line and object prefix

  static void Callback(vtkObject*, unsigned long, void* clientData, void* callData)
  {
    auto* self = static_cast<ErrorObserver*>(clientData);
    self->Failed = true;
    if (self->First.empty() && callData)
    {
      self->First = OneLine(static_cast<const char*>(callData));
    }
  }
  /// The text of a VTK error or warning ("ERROR: In FILE, line N\nCLASS (0x...): TEXT\n\n").
  static std::string OneLine(std::string message)
  {
    const std::size_t object = message.find("): ");
    if ((message.compare(0, 6, "ERROR:") == 0 || message.compare(0, 8, "Warning:") == 0) &&
      object != std::string::npos)
    {
      message.erase(0, object + 3);
    }
    std::replace(message.begin(), message.end(), '\n', ' ');
    message.erase(message.find_last_not_of(' ') + 1);
    return message;
  }
  /// `what`, followed by the first error if there was one, and by the first unwatched one.
  std::string Explain(const std::string& what) const
  {
    const std::string& detail = UnwatchedError();
    return (this->First.empty() ? what : what + ": " + this->First) +
      (detail.empty() ? "" : " (" + detail + ")");
  }
  /// The first error of an object no ErrorObserver watches (a reader's XML parser, say).
  static std::string& UnwatchedError()
  {
    static std::string first;
    return first;
  }
  /// Observe an algorithm and its executive.
  void Watch(vtkAlgorithm* algorithm)
  {
    vtkNew<vtkCallbackCommand> command;
    command->SetCallback(&ErrorObserver::Callback);
    command->SetClientData(this);
    algorithm->AddObserver(vtkCommand::ErrorEvent, command);
    algorithm->GetExecutive()->AddObserver(vtkCommand::ErrorEvent, command);
  }
};

int Fail(const std::string& message)
{
  std::cerr << "orc-render: " + message + "\n"; // one write: ranks' lines do not interleave
  return 2;
}

/// Parsed command line: option name -> its values.
class Options
{
public:
  bool Parse(int argc, char* argv[], std::string& error)
  {
    static const std::map<std::string, int> arity = { { "--size", 2 }, { "--camera-position", 3 },
      { "--focal-point", 3 }, { "--view-up", 3 }, { "--view-angle", 1 }, { "--parallel-scale", 1 },
      { "--azimuth", 1 }, { "--elevation", 1 }, { "--zoom", 1 }, { "--background", 3 },
      { "--png-alpha", 0 }, { "--preset", 1 }, { "--transfer-function", 1 },
      { "--unit-distance", 1 }, { "--array", 1 }, { "--sample-distance", 1 }, { "--leaf", 1 },
      { "--no-early-termination", 0 }, { "--preintegrate", 0 }, { "--max-error", 1 },
      { "--termination-opacity", 1 }, { "--threads", 1 },
      { "--segment-length", 1 }, { "--traversal", 1 }, { "--blend", 1 }, { "--blend-mode", 1 }, { "--float-output", 1 }, { "--stats", 1 },
      { "--schedule", 1 }, { "--brick", 1 }, { "--cache-fraction", 1 }, { "--host-sharing", 1 }, { "--repeat", 1 }, { "--orbit", 2 }, { "--instruction-set", 1 },
      { "--shade", 0 }, { "--ambient", 1 }, { "--diffuse", 1 }, { "--specular", 1 },
      { "--specular-power", 1 }, { "--geometry", 1 }, { "--gradient-opacity", 1 }, { "--help", 0 } };
    for (int i = 1; i < argc; ++i)
    {
      const std::string arg = argv[i];
      if (arg.size() > 2 && arg.compare(0, 2, "--") == 0)
      {
        auto it = arity.find(arg);
        if (it == arity.end())
        {
          error = "unknown option " + arg;
          return false;
        }
        if (i + it->second >= argc)
        {
          error = arg + " needs " + std::to_string(it->second) + " value(s)";
          return false;
        }
        std::vector<std::string>& values = this->Values[arg];
        values.assign(argv + i + 1, argv + i + 1 + it->second);
        i += it->second;
      }
      else
      {
        this->Positional.push_back(arg);
      }
    }
    return true;
  }

  bool Has(const std::string& name) const { return this->Values.count(name) != 0; }
  std::string Text(const std::string& name) const { return this->Values.at(name)[0]; }

  /// The option's values as numbers; false (with `error`) if one is not a finite number.
  bool Numbers(const std::string& name, double* out, std::string& error) const
  {
    const std::vector<std::string>& values = this->Values.at(name);
    for (size_t i = 0; i < values.size(); ++i)
    {
      char* end = nullptr;
      out[i] = std::strtod(values[i].c_str(), &end);
      if (end == values[i].c_str() || *end != '\0' || !std::isfinite(out[i]))
      {
        error = name + ": '" + values[i] + "' is not a number";
        return false;
      }
    }
    return true;
  }

  std::vector<std::string> Positional;

private:
  std::map<std::string, std::vector<std::string>> Values;
};


double FieldValue(vtkFieldData* fd, const char* name)
{
  vtkDataArray* a = fd->GetArray(name);
  return a ? a->GetTuple1(0) : 0.0;
}

/// A per-rank statistic of the last render summed over the ranks (0 on one rank).
double RankTotal(vtkFieldData* fd, const char* key)
{
  vtkDataArray* a = fd->GetArray((std::string("PerRank_") + key).c_str());
  double sum = 0;
  for (vtkIdType r = 0; a && r < a->GetNumberOfTuples(); ++r)
  {
    sum += a->GetTuple1(r);
  }
  return sum;
}

/// The names of the per-rank statistics (orc::RankStatistics); none without MPI.
std::vector<std::string> RankStatisticNames()
{
  std::vector<std::string> names;
#if OCTREERAYCAST_USE_MPI
  names.assign(orc::RankStatistics::Names(), orc::RankStatistics::Names() + orc::RankStatistics::Count);
#endif
  return names;
}

/// Each rank's statistics of a frame (orc::RankStatistics, as the field data's PerRank_ arrays hold
/// them; zero on one rank, which has no shared buffer), one object per rank.
Json::Value PerRankRows(vtkFieldData* fd, int ranks)
{
  Json::Value rows(Json::arrayValue);
  for (int r = 0; r < ranks; ++r)
  {
    Json::Value row;
    row["rank"] = r;
    for (const std::string& key : RankStatisticNames())
    {
      vtkDataArray* a = fd->GetArray(("PerRank_" + key).c_str());
      row[key] = a && a->GetNumberOfTuples() > r ? a->GetTuple1(r) : 0.0;
    }
    rows.append(row);
  }
  return rows;
}

/// What one frame after the first did: its time, and (on several ranks) the bricks' traffic.
struct FrameRecord
{
  double Seconds, BytesReceived, CacheHits, CacheMisses;
};

/**
 * Render `frames` more frames, warm (the octree and the tables are kept); before each, turn `camera`
 * by `azimuth` degrees about its view up (no camera: the same view again). Stops at an error.
 */
std::vector<FrameRecord> RenderFrames(
  vtkOctreeRayCaster* caster, vtkCamera* camera, int frames, double azimuth, const ErrorObserver& errors)
{
  std::vector<FrameRecord> records;
  for (int f = 0; f < frames && !errors.Failed; ++f)
  {
    if (camera)
    {
      camera->Azimuth(azimuth);
      camera->OrthogonalizeViewUp();
    }
    caster->Modified();
    caster->Update();
    vtkFieldData* fd = caster->GetOutput()->GetFieldData();
    records.push_back({ FieldValue(fd, "RenderSeconds"), RankTotal(fd, "bytes_received"),
      RankTotal(fd, "cache_hits"), RankTotal(fd, "cache_misses") });
  }
  return records;
}

/// The frames' times as PREFIX_seconds, and on several ranks what each moved (PREFIX_bytes_received,
/// PREFIX_cache_hits, PREFIX_cache_misses): its cache kept the rest.
void ReportFrames(const std::vector<FrameRecord>& frames, const std::string& prefix, bool traffic, Json::Value& stats)
{
  for (const FrameRecord& f : frames)
  {
    stats[prefix + "_seconds"].append(f.Seconds);
    if (traffic)
    {
      stats[prefix + "_bytes_received"].append(f.BytesReceived);
      stats[prefix + "_cache_hits"].append(f.CacheHits);
      stats[prefix + "_cache_misses"].append(f.CacheMisses);
    }
  }
}


/// MPI for the whole run: with mpirun -np N, the N ranks render together.
class MPISession
{
public:
#if OCTREERAYCAST_USE_MPI
  MPISession(int* argc, char*** argv)
  {
    this->Controller->Initialize(argc, argv);
    vtkMultiProcessController::SetGlobalController(this->Controller);
    this->BaselineResidentBytes = orc::ResidentBytes(); // libraries loaded, no data read yet
  }
  ~MPISession()
  {
    vtkMultiProcessController::SetGlobalController(nullptr);
    this->Controller->Finalize();
  }
  int Rank() const { return this->Controller->GetLocalProcessId(); }
  int Ranks() const { return this->Controller->GetNumberOfProcesses(); }
#else // built without MPI: one process
  MPISession(int*, char***) { this->BaselineResidentBytes = orc::ResidentBytes(); }
  int Rank() const { return 0; }
  int Ranks() const { return 1; }
#endif
  template <typename V>
  void AllReduce(const V* mine, V* result, int operation)
  {
#if OCTREERAYCAST_USE_MPI
    if (this->Ranks() > 1)
    {
      this->Controller->AllReduce(mine, result, 1, operation);
      return;
    }
#endif
    (void)operation;
    *result = *mine;
  }
  /// Collective: every rank's `mine`, in rank order, on rank 0 (elsewhere, only `mine`).
  std::vector<double> GatherAtFirst(double mine)
  {
    std::vector<double> all(static_cast<std::size_t>(this->Ranks()), mine);
#if OCTREERAYCAST_USE_MPI
    if (this->Ranks() > 1)
    {
      this->Controller->Gather(&mine, all.data(), 1, 0);
    }
#endif
    return all;
  }
  /// The memory this process held resident once MPI had started, before anything was read.
  double GetBaselineResidentBytes() const { return this->BaselineResidentBytes; }

private:
#if OCTREERAYCAST_USE_MPI
  vtkNew<vtkMPIController> Controller;
#endif
  double BaselineResidentBytes = 0;
};

/// What the input is, recorded before rendering: the whole volume's, on every rank.
struct InputDescription
{
  int Dimensions[3] = { 0, 0, 0 };
  std::string ScalarType;
  double Range[2] = { 0, 0 }; // over the whole volume (all ranks' pieces)
  double WorldBounds[6] = { 0, 0, 0, 0, 0, 0 };
};

/// Read this rank's piece and describe the whole input; false (with `error`) if it cannot be read.
bool DescribeInput(vtkAlgorithm* reader, const Options& options, MPISession& mpi,
  ErrorObserver& errors, InputDescription& input, std::string& error);

/**
 * VTK prints the errors of objects that nobody observes (a reader's XML parser, say) as they come,
 * over several lines, before the error of the reader that failed. This window keeps the first of
 * them instead, so that orc-render still ends with the one line that says what went wrong, and says
 * it in full; warnings are printed, one line each. (VTK's logger, which would print them all first,
 * is silenced where the window is installed.)
 */
class MessageWindow : public vtkOutputWindow
{
public:
  static MessageWindow* New();
  vtkTypeMacro(MessageWindow, vtkOutputWindow);
  void DisplayErrorText(const char* text) override
  {
    std::string& first = ErrorObserver::UnwatchedError();
    if (first.empty() && text)
    {
      first = ErrorObserver::OneLine(text);
    }
  }
  void DisplayWarningText(const char* text) override
  {
    std::cerr << "orc-render: warning: " << ErrorObserver::OneLine(text ? text : "") << "\n";
  }
  void DisplayGenericWarningText(const char* text) override { this->DisplayWarningText(text); }
};
vtkStandardNewMacro(MessageWindow);

int Run(int argc, char* argv[], MPISession& mpi);

} // namespace

int main(int argc, char* argv[])
{
  MPISession mpi(&argc, &argv);
  vtkLogger::SetStderrVerbosity(vtkLogger::VERBOSITY_OFF);
  vtkNew<MessageWindow> window;
  vtkOutputWindow::SetInstance(window);
  return Run(argc, argv, mpi);
}

namespace
{

bool DescribeInput(vtkAlgorithm* reader, const Options& options, MPISession& mpi,
  ErrorObserver& errors, InputDescription& input, std::string& error)
{
  const std::string path = options.Positional[0];
  reader->UpdateInformation();
  int whole[6];
  reader->GetOutputInformation(0)->Get(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), whole);
  int piece[6];
  std::copy(whole, whole + 6, piece);
#if OCTREERAYCAST_USE_MPI
  vtkPOctreeRayCaster::ComputePieceExtent(mpi.Rank(), mpi.Ranks(), whole, piece);
#endif
  reader->UpdateExtent(piece);
  vtkImageData* volume = vtkImageData::SafeDownCast(reader->GetOutputDataObject(0));
  // Every rank says whether it could read, so that none waits for another in the reduction.
  int failed = errors.Failed || !volume || volume->GetNumberOfPoints() == 0 ? 1 : 0;
  vtkDataArray* scalars = nullptr;
  if (!failed)
  {
    scalars = options.Has("--array")
      ? volume->GetPointData()->GetArray(options.Text("--array").c_str())
      : volume->GetPointData()->GetScalars();
    failed = scalars ? 0 : 2;
  }
  int worst = failed;
  mpi.AllReduce(&failed, &worst, vtkCommunicator::MAX_OP);
  if (worst == 1)
  {
    error = errors.Explain("could not read a volume from " + path);
    return false;
  }
  if (worst == 2)
  {
    error = options.Has("--array") ? "no point array named '" + options.Text("--array") + "'"
                                   : std::string("the volume has no point scalars");
    return false;
  }
  for (int k = 0; k < 3; ++k)
  {
    input.Dimensions[k] = whole[2 * k + 1] - whole[2 * k] + 1;
  }
  input.ScalarType = scalars->GetDataTypeAsString();
  double mine[2];
  scalars->GetRange(mine, 0);
  double negatedLow = -mine[0];
  mpi.AllReduce(&negatedLow, &input.Range[0], vtkCommunicator::MAX_OP);
  input.Range[0] = -input.Range[0];
  mpi.AllReduce(&mine[1], &input.Range[1], vtkCommunicator::MAX_OP);
  vtkOctreeRayCaster::ComputeWorldBounds(volume, whole, input.WorldBounds);
  return true;
}

/// Set the error and fail a step (its caller ends orc-render with the error: see Fail).
bool Refuse(std::string& error, const std::string& message)
{
  error = message;
  return false;
}

/// The transfer function (a file, or a preset chosen by the range), the gradient opacity, the unit
/// distance, and Shade with its coefficients.
bool ConfigureProperty(const Options& options, const double range[2], vtkVolumeProperty* property, std::string& error)
{
  property->SetInterpolationTypeToLinear();
  if (options.Has("--transfer-function"))
  {
    if (!orc::LoadTransferFunctionFile(options.Text("--transfer-function"), property, error))
    {
      return false; // the error says why
    }
  }
  else
  {
    const std::string preset =
      options.Has("--preset") ? options.Text("--preset") : (range[0] < -500 ? "ct-bone" : "mri");
    if (!orc::LoadPreset(preset, range, property, error))
    {
      return false; // the error says why
    }
  }
  if (options.Has("--gradient-opacity") &&
    !orc::LoadGradientOpacityFile(options.Text("--gradient-opacity"), property, error))
  {
    return false; // the error says why
  }
  double value[3];
  if (options.Has("--unit-distance"))
  {
    if (!options.Numbers("--unit-distance", value, error) || !(value[0] > 0))
    {
      return Refuse(error, error.empty() ? "--unit-distance must be positive" : error);
    }
    property->SetScalarOpacityUnitDistance(value[0]);
  }
  property->SetShade(options.Has("--shade") ? 1 : 0);
  using Coefficient = void (vtkVolumeProperty::*)(double);
  const std::pair<const char*, Coefficient> coefficients[] = { { "--ambient", &vtkVolumeProperty::SetAmbient },
    { "--diffuse", &vtkVolumeProperty::SetDiffuse }, { "--specular", &vtkVolumeProperty::SetSpecular },
    { "--specular-power", &vtkVolumeProperty::SetSpecularPower } };
  for (const auto& coefficient : coefficients)
  {
    if (options.Has(coefficient.first))
    {
      if (!options.Numbers(coefficient.first, value, error) || !(value[0] >= 0))
      {
        return Refuse(error, error.empty() ? std::string(coefficient.first) + " must be at least 0" : error);
      }
      (property->*coefficient.second)(value[0]);
    }
  }
  return true;
}

/// The options of several ranks: schedule, bricks and their cache, host sharing.
bool ConfigureRanks(const Options& options, vtkOctreeRayCaster* caster, std::string& error)
{
#if OCTREERAYCAST_USE_MPI
  vtkPOctreeRayCaster* ranks = vtkPOctreeRayCaster::SafeDownCast(caster);
  double value[3];
  if (options.Has("--schedule"))
  {
    static const std::map<std::string, int> schedules = {
      { "contiguous", vtkPOctreeRayCaster::CONTIGUOUS },
      { "interleaved", vtkPOctreeRayCaster::INTERLEAVED },
      { "stealing", vtkPOctreeRayCaster::STEALING },
      { "interleaved-stealing", vtkPOctreeRayCaster::INTERLEAVED_STEALING } };
    auto it = schedules.find(options.Text("--schedule"));
    if (it == schedules.end())
    {
      return Refuse(error, "--schedule must be contiguous, interleaved, stealing or interleaved-stealing");
    }
    ranks->SetSchedule(it->second);
  }
  if (options.Has("--brick"))
  {
    if (!options.Numbers("--brick", value, error))
    {
      return false; // the error says why
    }
    if (value[0] < 1 || value[0] > 1e9 || value[0] != std::floor(value[0]))
    {
      return Refuse(error, "--brick must be a whole number of at least 1");
    }
    ranks->SetBrickSize(static_cast<int>(value[0]));
  }
  if (options.Has("--cache-fraction"))
  {
    if (!options.Numbers("--cache-fraction", value, error) || !(value[0] > 0 && value[0] <= 1))
    {
      return Refuse(error, error.empty() ? "--cache-fraction must be in (0, 1]" : error);
    }
    ranks->SetCacheFraction(value[0]);
  }
  if (options.Has("--host-sharing"))
  {
    const std::string sharing = options.Text("--host-sharing");
    if (sharing != "on" && sharing != "off")
    {
      return Refuse(error, "--host-sharing must be on or off");
    }
    ranks->SetHostSharing(sharing == "on");
  }
#else
  (void)caster;
  for (const char* name : { "--schedule", "--brick", "--cache-fraction", "--host-sharing" })
  {
    if (options.Has(name))
    {
      return Refuse(error, std::string(name) + " is for several ranks: this orc-render was built without MPI");
    }
  }
#endif
  return true;
}

/// What is rendered and how large: the array (--array) and the image size (--size).
bool ConfigureImage(const Options& options, vtkOctreeRayCaster* caster, int size[2], std::string& error)
{
  double value[3];
  if (options.Has("--array"))
  {
    caster->SetInputArrayToProcess(
      0, 0, 0, vtkDataObject::FIELD_ASSOCIATION_POINTS, options.Text("--array").c_str());
  }
  if (options.Has("--size"))
  {
    if (!options.Numbers("--size", value, error))
    {
      return false; // the error says why
    }
    if (value[0] < 1 || value[1] < 1 || value[0] > 65536 || value[1] > 65536 ||
      value[0] != std::floor(value[0]) || value[1] != std::floor(value[1]))
    {
      return Refuse(error, "--size needs two whole numbers from 1 to 65536");
    }
    size[0] = static_cast<int>(value[0]);
    size[1] = static_cast<int>(value[1]);
  }
  caster->SetImageSize(size);
  return true;
}

/// How the march is cut up and run: the octree's leaf size, the threads, the task length and the
/// pixel order.
bool ConfigureWork(const Options& options, vtkOctreeRayCaster* caster, std::string& error)
{
  double value[3];
  struct IntegerOption
  {
    const char* Name;
    double Min;
    void (vtkOctreeRayCaster::*Set)(int);
  };
  for (const IntegerOption& o : { IntegerOption{ "--leaf", 0, &vtkOctreeRayCaster::SetLeafSize },
         IntegerOption{ "--threads", 1, &vtkOctreeRayCaster::SetNumberOfThreads },
         IntegerOption{ "--segment-length", 1, &vtkOctreeRayCaster::SetSegmentLength } })
  {
    if (options.Has(o.Name))
    {
      if (!options.Numbers(o.Name, value, error))
      {
        return false; // the error says why
      }
      if (value[0] < o.Min || value[0] > 1e9 || value[0] != std::floor(value[0]))
      {
        return Refuse(error, std::string(o.Name) + " needs a whole number of at least " +
          std::to_string(static_cast<int>(o.Min)));
      }
      (caster->*o.Set)(static_cast<int>(value[0]));
    }
  }
  if (options.Has("--traversal"))
  {
    const std::string t = options.Text("--traversal");
    if (t != "hilbert" && t != "scanline")
    {
      return Refuse(error, "--traversal must be hilbert or scanline");
    }
    caster->SetPixelOrder(t == "hilbert" ? vtkOctreeRayCaster::HILBERT : vtkOctreeRayCaster::SCANLINE);
  }
  return true;
}

/// Where samples are taken and when a ray stops: the sample distance or an error bound,
/// preintegration, and early termination.
bool ConfigureSampling(const Options& options, vtkOctreeRayCaster* caster, std::string& error)
{
  double value[3];
  if (options.Has("--sample-distance"))
  {
    if (!options.Numbers("--sample-distance", value, error) || !(value[0] > 0))
    {
      return Refuse(error, error.empty() ? "--sample-distance must be positive" : error);
    }
    caster->SetSampleDistance(value[0]);
  }
  if (options.Has("--no-early-termination"))
  {
    caster->EarlyRayTerminationOff();
  }
  caster->SetPreIntegration(options.Has("--preintegrate"));
  if (options.Has("--max-error"))
  {
    if (!options.Numbers("--max-error", value, error) || !(value[0] > 0 && value[0] <= 1))
    {
      return Refuse(error, error.empty() ? "--max-error must be in (0, 1]" : error);
    }
    if (options.Has("--sample-distance"))
    {
      return Refuse(error, "--max-error replaces --sample-distance: give one");
    }
    caster->SetMaximumError(value[0]);
  }
  if (options.Has("--termination-opacity"))
  {
    if (!options.Numbers("--termination-opacity", value, error) || !(value[0] > 0 && value[0] <= 1))
    {
      return Refuse(error, error.empty() ? "--termination-opacity must be in (0, 1]" : error);
    }
    caster->SetEarlyRayTerminationThreshold(value[0]);
  }
  return true;
}

/// How a ray's samples make a pixel: the blend mode, and the background behind it.
bool ConfigureBlend(const Options& options, vtkOctreeRayCaster* caster, std::string& error)
{
  if (options.Has("--blend") && options.Has("--blend-mode"))
  {
    return Refuse(error, "--blend and --blend-mode are the same option: give one");
  }
  const char* blendOption = options.Has("--blend-mode") ? "--blend-mode" : "--blend";
  if (options.Has(blendOption))
  {
    static const std::map<std::string, int> blends = {
      { "composite", vtkOctreeRayCaster::COMPOSITE_BLEND },
      { "maximum", vtkOctreeRayCaster::MAXIMUM_INTENSITY_BLEND },
      { "mip", vtkOctreeRayCaster::MAXIMUM_INTENSITY_BLEND },
      { "minimum", vtkOctreeRayCaster::MINIMUM_INTENSITY_BLEND },
      { "minip", vtkOctreeRayCaster::MINIMUM_INTENSITY_BLEND },
      { "average", vtkOctreeRayCaster::AVERAGE_INTENSITY_BLEND } };
    const auto blend = blends.find(options.Text(blendOption));
    if (blend == blends.end())
    {
      return Refuse(error, std::string(blendOption) +
          " must be composite, maximum (mip), minimum (minip) or average");
    }
    caster->SetBlendMode(blend->second);
  }
  if (options.Has("--background"))
  {
    double colour[3];
    if (!options.Numbers("--background", colour, error))
    {
      return false; // the error says why
    }
    caster->SetBackground(colour);
  }
  return true;
}

/// The caster's options, step by step (each refuses what it cannot take, and says why); then those
/// of several ranks (ConfigureRanks).
bool ConfigureCaster(const Options& options, vtkOctreeRayCaster* caster, int size[2], std::string& error)
{
  return ConfigureImage(options, caster, size, error) && ConfigureWork(options, caster, error) &&
    ConfigureSampling(options, caster, error) && ConfigureBlend(options, caster, error) &&
    ConfigureRanks(options, caster, error);
}

/// The camera: framed like vtkRenderer::ResetCamera (from +y, +z up), or placed as asked, then moved.
bool SetUpCamera(const Options& options, const InputDescription& input, const int size[2], vtkCamera* camera,
  std::string& error)
{
  double value[3];
  const bool placed = options.Has("--camera-position") || options.Has("--focal-point");
  if (options.Has("--view-angle"))
  {
    if (!options.Numbers("--view-angle", value, error) || !(value[0] > 0 && value[0] < 180))
    {
      return Refuse(error, error.empty() ? "--view-angle must be in (0, 180)" : error);
    }
    camera->SetViewAngle(value[0]);
  }
  if (!placed)
  {
    // Look from +y, +z up: the front of a head whose +y is anterior (RAS, and the bundled CT).
    camera->SetPosition(0, 1, 0);
    camera->SetFocalPoint(0, 0, 0);
    camera->SetViewUp(0, 0, 1);
  }
  if (options.Has("--view-up"))
  {
    if (!options.Numbers("--view-up", value, error))
    {
      return false; // the error says why
    }
    camera->SetViewUp(value);
  }
  if (placed)
  {
    if (!options.Has("--camera-position") || !options.Has("--focal-point"))
    {
      return Refuse(error, "--camera-position and --focal-point go together");
    }
    if (!options.Numbers("--camera-position", value, error))
    {
      return false; // the error says why
    }
    camera->SetPosition(value);
    if (!options.Numbers("--focal-point", value, error))
    {
      return false; // the error says why
    }
    camera->SetFocalPoint(value);
  }
  else
  {
    const double* bounds = input.WorldBounds;
    vtkOctreeRayCaster::ResetCamera(camera, bounds, static_cast<double>(size[0]) / size[1]);
  }
  if (options.Has("--parallel-scale"))
  {
    if (!options.Numbers("--parallel-scale", value, error) || !(value[0] > 0))
    {
      return Refuse(error, error.empty() ? "--parallel-scale must be positive" : error);
    }
    camera->ParallelProjectionOn();
    camera->SetParallelScale(value[0]);
  }
  for (const char* name : { "--azimuth", "--elevation", "--zoom" })
  {
    if (!options.Has(name))
    {
      continue;
    }
    if (!options.Numbers(name, value, error))
    {
      return false; // the error says why
    }
    const std::string n = name;
    if (n == "--azimuth")
    {
      camera->Azimuth(value[0]);
    }
    else if (n == "--elevation")
    {
      camera->Elevation(value[0]);
      camera->OrthogonalizeViewUp();
    }
    else if (!(value[0] > 0))
    {
      return Refuse(error, "--zoom must be positive");
    }
    else
    {
      camera->Zoom(value[0]);
    }
  }
  return true;
}

/// The frames after the first: the same view again (--repeat), then a camera path (--orbit).
struct FramePlan
{
  int Repeats = 0;
  int OrbitFrames = 0;
  double OrbitDegrees = 0;
};

/// The instruction set to run on, and the frames after the first.
bool PlanFrames(const Options& options, FramePlan& plan, std::string& error)
{
  double value[3];
  if (options.Has("--instruction-set") && !orc::ForceClassifierTarget(options.Text("--instruction-set")))
  {
    std::string known;
    for (const std::string& name : orc::AvailableClassifierTargets())
    {
      known += " " + name;
    }
    return Refuse(error, "--instruction-set must be one of:" + known);
  }
  if (options.Has("--repeat"))
  {
    if (!options.Numbers("--repeat", value, error) || value[0] < 0 || value[0] > 10000 ||
      value[0] != std::floor(value[0]))
    {
      return Refuse(error, error.empty() ? "--repeat needs a whole number from 0 to 10000" : error);
    }
    plan.Repeats = static_cast<int>(value[0]);
  }

  if (options.Has("--orbit"))
  {
    if (!options.Numbers("--orbit", value, error) || value[0] < 1 || value[0] > 10000 ||
      value[0] != std::floor(value[0]) || !std::isfinite(value[1]))
    {
      return Refuse(error, error.empty() ? "--orbit needs a whole number of frames from 1 to 10000 and an angle" : error);
    }
    plan.OrbitFrames = static_cast<int>(value[0]);
    plan.OrbitDegrees = value[1];
  }
  return true;
}

/// Write the PNG (RGB, or RGBA with --png-alpha) and, if asked, the float RGBA as .vti.
bool WriteImages(const Options& options, vtkImageData* image, const std::string& outputPath, ErrorObserver& errors,
  std::string& error)
{
  vtkNew<vtkImageExtractComponents> rgb;
  rgb->SetInputData(image);
  rgb->SetComponents(0, 1, 2);
  vtkNew<vtkPNGWriter> png;
  errors.Watch(png);
  png->SetFileName(outputPath.c_str());
  if (options.Has("--png-alpha"))
  {
    png->SetInputData(image);
  }
  else
  {
    png->SetInputConnection(rgb->GetOutputPort());
  }
  png->Write();
  if (errors.Failed || png->GetErrorCode() != 0)
  {
    return Refuse(error, errors.Explain("could not write " + outputPath));
  }
  if (options.Has("--float-output"))
  {
    vtkNew<vtkXMLImageDataWriter> writer;
    errors.Watch(writer);
    writer->SetFileName(options.Text("--float-output").c_str());
    writer->SetInputData(image);
    if (!writer->Write() || errors.Failed)
    {
      return Refuse(error, errors.Explain("could not write " + options.Text("--float-output")));
    }
  }
  return true;
}

/// Each rank's memory gauges, gathered at rank 0: its resident memory once MPI had started, before
/// anything was read, and its share of the host's memory after its last frame (PSS, read once: it
/// walks every mapping of the process, milliseconds that no frame should pay).
struct RankMemory
{
  std::vector<double> Baselines, Shares;
};

/// The input and the settings of the render (caster, property, ranks).
void ReportSettings(const std::string& inputPath, const std::string& outputPath, const InputDescription& input,
  const int size[2], vtkOctreeRayCaster* caster, vtkFieldData* first, const MPISession& mpi, Json::Value& stats)
{
  stats["input"] = inputPath;
  stats["output"] = outputPath;
  const int* dims = input.Dimensions;
  for (int k = 0; k < 3; ++k)
  {
    stats["volume_dimensions"].append(dims[k]);
  }
  stats["scalar_type"] = input.ScalarType;
  stats["image_size"].append(size[0]);
  stats["image_size"].append(size[1]);
  stats["leaf_size"] = caster->GetLeafSize();
  stats["early_termination"] = caster->GetEarlyRayTermination();
  stats["preintegration"] = caster->GetPreIntegration();
  if (caster->GetMaximumError() > 0)
  {
    stats["max_error"] = caster->GetMaximumError();
  }
  stats["shade"] = caster->GetVolumeProperty()->GetShade() != 0;
  stats["gradient_opacity"] = caster->GetVolumeProperty()->HasGradientOpacity() &&
    !caster->GetVolumeProperty()->GetDisableGradientOpacity();
  static const char* const blendNames[] = { "composite", "maximum", "minimum", "average" };
  stats["blend_mode"] = blendNames[caster->GetBlendMode()];
  stats["ranks"] = mpi.Ranks();
  stats["instruction_set"] = orc::ClassifierTarget();
#if OCTREERAYCAST_USE_MPI
  if (mpi.Ranks() > 1)
  {
    vtkPOctreeRayCaster* ranks = vtkPOctreeRayCaster::SafeDownCast(caster);
    stats["schedule"] = ranks->GetSchedule();
    stats["brick_size"] = ranks->GetBrickSize();
    stats["cache_fraction"] = ranks->GetCacheFraction();
    stats["host_sharing"] = ranks->GetHostSharing();
    stats["bricks"] = static_cast<Json::Int64>(FieldValue(first, "Bricks"));
    stats["cache_budget_bytes"] = FieldValue(first, "CacheBudgetBytes");
  }
#endif
}

/// Per rank, and their totals (zero on one rank, which has no shared buffer); with frames after the
/// first, the last one's per rank too (warm: what the first frame's fetching and building leave out).
void ReportRanks(vtkOctreeRayCaster* caster, vtkFieldData* first, bool laterFrames, const MPISession& mpi,
  Json::Value& stats)
{
  stats["per_rank"] = PerRankRows(first, mpi.Ranks());
  vtkFieldData* last = caster->GetOutput()->GetFieldData();
  if (laterFrames)
  {
    stats["last_per_rank"] = PerRankRows(last, mpi.Ranks());
    stats["last_march_seconds"] = FieldValue(last, "MarchSeconds");
  }
  for (const std::string& key : RankStatisticNames())
  {
    if (key == "rays" || key == "samples")
    {
      continue; // totals come from the field data below
    }
    double sum = 0, peak = 0;
    for (const Json::Value& row : stats["per_rank"])
    {
      sum += row[key].asDouble();
      peak = std::max(peak, row[key].asDouble());
    }
    stats[key] = key.compare(0, 5, "peak_") == 0 ? peak : sum;
  }
}

/// What the first render did and how long its stages took.
void ReportWork(vtkFieldData* first, const MPISession& mpi, Json::Value& stats)
{
  static const std::pair<const char*, const char*> keys[] = { { "rays", "Rays" },
    { "samples", "Samples" }, { "samples_classified", "SamplesClassified" }, { "segments", "Segments" },
    { "transparent_nodes_skipped", "TransparentNodesSkipped" },
    { "early_terminations", "EarlyTerminations" }, { "octree_nodes", "OctreeNodes" },
    { "tasks", "Tasks" }, { "threads", "Threads" } };
  for (const auto& k : keys)
  {
    stats[k.first] = static_cast<Json::Int64>(FieldValue(first, k.second));
  }
  stats["sample_distance"] = FieldValue(first, "SampleDistance");
  if (vtkDataArray* levels = first->GetArray("NodeStepLeaves"))
  {
    for (vtkIdType l = 0; l < levels->GetNumberOfTuples(); ++l)
    {
      stats["node_step_leaves"].append(static_cast<Json::Int64>(levels->GetTuple1(l)));
    }
  }
  stats["octree_build_seconds"] = FieldValue(first, "OctreeBuildSeconds");
  if (first->GetArray("GeometryTriangles"))
  {
    stats["geometry_triangles"] = static_cast<Json::Int64>(FieldValue(first, "GeometryTriangles"));
    stats["geometry_build_seconds"] = FieldValue(first, "GeometryBuildSeconds");
  }
  stats["classification_seconds"] = FieldValue(first, "ClassificationSeconds");
  stats["march_seconds"] = FieldValue(first, "MarchSeconds");
  stats["render_seconds"] = FieldValue(first, "RenderSeconds");
  if (mpi.Ranks() == 1)
  {
    stats["cpu_seconds"] = FieldValue(first, "CpuSeconds"); // no per-rank loop: the whole render
  }
}

/// Memory: each process's baseline (MPI started, nothing read), its peak (on several ranks, per
/// rank as its render measured it, and the largest of them above) and its share of the host after
/// the last frame (the ranks' shares add up to what the host holds for them).
void ReportMemory(const RankMemory& memory, const MPISession& mpi, Json::Value& stats)
{
  stats["baseline_resident_bytes"] = memory.Baselines[0];
  if (mpi.Ranks() == 1)
  {
    stats["peak_resident_bytes"] = orc::PeakResidentBytes();
  }
  stats["proportional_resident_bytes"] = std::accumulate(memory.Shares.begin(), memory.Shares.end(), 0.0);
  for (const char* rows : { "per_rank", "last_per_rank" })
  {
    if (stats.isMember(rows))
    {
      for (Json::Value& row : stats[rows])
      {
        row["baseline_resident_bytes"] = memory.Baselines[row["rank"].asUInt()];
        row["proportional_resident_bytes"] = memory.Shares[row["rank"].asUInt()];
      }
    }
  }
}

/// The camera the last frame was rendered with.
void ReportCamera(vtkOctreeRayCaster* caster, Json::Value& stats)
{
  vtkCamera* used = caster->GetLastCamera();
  for (int k = 0; k < 3; ++k)
  {
    stats["camera"]["position"].append(used->GetPosition()[k]);
    stats["camera"]["focal_point"].append(used->GetFocalPoint()[k]);
    stats["camera"]["view_up"].append(used->GetViewUp()[k]);
  }
  stats["camera"]["view_angle"] = used->GetViewAngle();
  stats["camera"]["parallel_projection"] = used->GetParallelProjection() != 0;
  stats["camera"]["parallel_scale"] = used->GetParallelScale();
}

/// What the first render did (and the frames after it), for --stats: the input, the settings, per
/// rank and in total, and the camera used.
Json::Value Statistics(const std::string& inputPath, const std::string& outputPath, const InputDescription& input,
  const int size[2], vtkOctreeRayCaster* caster, vtkFieldData* first, const std::vector<FrameRecord>& warm,
  const std::vector<FrameRecord>& orbit, const MPISession& mpi, const RankMemory& memory)
{
  Json::Value stats;
  ReportSettings(inputPath, outputPath, input, size, caster, first, mpi, stats);
  ReportRanks(caster, first, !warm.empty() || !orbit.empty(), mpi, stats);
  ReportWork(first, mpi, stats);
  ReportMemory(memory, mpi, stats);
  ReportFrames(warm, "repeat", mpi.Ranks() > 1, stats);
  ReportFrames(orbit, "orbit", mpi.Ranks() > 1, stats);
  ReportCamera(caster, stats);
  return stats;
}

/// The few lines orc-render prints: what it wrote, and what the render did.
void PrintSummary(const std::string& inputPath, const std::string& outputPath, const InputDescription& input,
  const int size[2], const Json::Value& stats, const MPISession& mpi)
{
  const int* dims = input.Dimensions;
  std::cout << "wrote " << outputPath << " (" << size[0] << "x" << size[1] << ") from "
            << inputPath << " (" << dims[0] << "x" << dims[1] << "x" << dims[2] << " "
            << input.ScalarType << ")\n"
            << "  rays " << stats["rays"].asInt64() << ", samples " << stats["samples"].asInt64()
            << ", transparent nodes skipped " << stats["transparent_nodes_skipped"].asInt64()
            << ", early terminations " << stats["early_terminations"].asInt64() << "\n"
            << "  octree " << stats["octree_build_seconds"].asDouble() << " s, classification "
            << stats["classification_seconds"].asDouble() << " s, marching "
            << stats["march_seconds"].asDouble() << " s, total "
            << stats["render_seconds"].asDouble() << " s on " << stats["threads"].asInt64()
            << " threads x " << mpi.Ranks() << " ranks\n";
}

/// Read the geometry file (now, so that a bad file is named as such) onto the caster's input 1.
bool ConnectGeometry(
  const std::string& path, vtkOctreeRayCaster* caster, ErrorObserver& errors, std::string& error)
{
  vtkSmartPointer<vtkAlgorithm> geometry = orc::MakeGeometryReader(path, error);
  if (!geometry)
  {
    return false;
  }
  errors.Watch(geometry);
  geometry->Update(); // every rank takes all of it
  if (errors.Failed)
  {
    return Refuse(error, errors.Explain("could not read geometry from " + path));
  }
  caster->SetGeometryConnection(geometry->GetOutputPort());
  return true;
}

/// The statistics as JSON, to the file --stats names (if it does).
bool WriteStatistics(const Options& options, const Json::Value& stats, std::string& error)
{
  if (!options.Has("--stats"))
  {
    return true;
  }
  std::ofstream out(options.Text("--stats"));
  out << stats.toStyledString();
  return out ? true : Refuse(error, "could not write " + options.Text("--stats"));
}

/// Parse the command line into `options`: true to go on and render; else false, with orc-render's
/// exit code (0 after --help, or the error's, with the usage).
bool ParseCommandLine(int argc, char* argv[], Options& options, int& exitCode)
{
  std::string error;
  if (!options.Parse(argc, argv, error))
  {
    std::cerr << Usage;
    exitCode = Fail(error);
    return false;
  }
  if (options.Has("--help"))
  {
    std::cout << Usage;
    exitCode = 0;
    return false;
  }
  if (options.Positional.size() != 2)
  {
    std::cerr << Usage;
    exitCode = Fail("expected INPUT and OUTPUT.png");
    return false;
  }
  return true;
}

int Run(int argc, char* argv[], MPISession& mpi)
{
  Options options;
  int exitCode = 0;
  if (!ParseCommandLine(argc, argv, options, exitCode))
  {
    return exitCode;
  }
  std::string error;
  const std::string inputPath = options.Positional[0], outputPath = options.Positional[1];
  ErrorObserver errors;

  // Read this rank's piece only (the whole volume on one rank): the extent the caster will ask
  // for, so that the render reuses it. What the input is, is recorded now; the reader's output may
  // be re-executed or cropped by the render, so nothing of it is held across caster->Update().
  vtkSmartPointer<vtkAlgorithm> reader = orc::MakeVolumeReader(inputPath, error);
  if (!reader)
  {
    return Fail(error);
  }
  errors.Watch(reader);
  InputDescription input;
  if (!DescribeInput(reader, options, mpi, errors, input, error))
  {
    return Fail(error);
  }

  vtkNew<vtkVolumeProperty> property;
#if OCTREERAYCAST_USE_MPI
  vtkNew<vtkPOctreeRayCaster> caster; // with one process, vtkOctreeRayCaster
#else
  vtkNew<vtkOctreeRayCaster> caster;
#endif
  errors.Watch(caster);
  caster->SetInputConnection(reader->GetOutputPort());
  if (mpi.Ranks() > 1)
  {
    // Nothing else reads the piece: the caster lets it go once its bricks are built, and asks the
    // reader for no voxels while they stay current (vtkPOctreeRayCaster).
    vtkDemandDrivenPipeline::SafeDownCast(reader->GetExecutive())->SetReleaseDataFlag(0, 1);
  }
  caster->SetVolumeProperty(property);
  int size[2] = { 512, 512 };
  vtkNew<vtkCamera> camera;
  FramePlan plan;
  if (!ConfigureProperty(options, input.Range, property, error) ||
    !ConfigureCaster(options, caster, size, error) || !SetUpCamera(options, input, size, camera, error) ||
    !PlanFrames(options, plan, error))
  {
    return Fail(error);
  }
  caster->SetCamera(camera);
  caster->SetFloatOutput(options.Has("--float-output"));
  if (options.Has("--geometry") && !ConnectGeometry(options.Text("--geometry"), caster, errors, error))
  {
    return Fail(error);
  }

  caster->Update();
  vtkNew<vtkFieldData> first; // what the first (cold) render did
  first->DeepCopy(caster->GetOutput()->GetFieldData());
  const std::vector<FrameRecord> warm = RenderFrames(caster, nullptr, plan.Repeats, 0.0, errors);
  const std::vector<FrameRecord> orbit = RenderFrames(caster, camera, plan.OrbitFrames, plan.OrbitDegrees, errors);
  const RankMemory memory{ mpi.GatherAtFirst(mpi.GetBaselineResidentBytes()),
    mpi.GatherAtFirst(orc::ProportionalResidentBytes()) };
  vtkImageData* image = caster->GetOutput();
  if (errors.Failed || !image)
  {
    return Fail(errors.Explain("rendering failed"));
  }
  if (mpi.Rank() != 0)
  {
    return 0; // the image and the report are rank 0's
  }
  if (image->GetNumberOfPoints() == 0)
  {
    return Fail(errors.Explain("rendering failed"));
  }
  if (!WriteImages(options, image, outputPath, errors, error))
  {
    return Fail(error);
  }
  const Json::Value stats = Statistics(inputPath, outputPath, input, size, caster, first, warm, orbit, mpi, memory);
  if (!WriteStatistics(options, stats, error))
  {
    return Fail(error);
  }
  PrintSummary(inputPath, outputPath, input, size, stats, mpi);
  return 0;
}
} // namespace
