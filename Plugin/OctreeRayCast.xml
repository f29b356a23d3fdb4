<!-- SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers -->
<!-- SPDX-License-Identifier: BSD-3-Clause -->
<ServerManagerConfiguration>
  <ProxyGroup name="filters">
    <SourceProxy name="OctreeRayCast" class="vtkPOctreeRayCaster" label="Octree Ray Cast">
      <Documentation
        short_help="Render image data to an RGBA image by octree-classified ray casting."
        long_help="Ray casts a volume through a min-max octree classified by a summed-area table (Yu, Li and Liu), on every rank of the session, and outputs the rendered RGBA image.">
        The output is a 2-D image (ImageSize) with unsigned char RGBA point scalars "Image"; show it with
        Map Scalars off to see its true colours. The transfer function is given as RGB points
        (x, r, g, b) and scalar opacity points (x, alpha); the view as a camera, or framed
        automatically. With several ranks (pvbatch, pvserver under mpirun) the volume's bricks are
        shared among the ranks and the image gathered to rank 0.
      </Documentation>
      <InputProperty name="Input" command="SetInputConnection">
        <ProxyGroupDomain name="groups">
          <Group name="sources"/>
          <Group name="filters"/>
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkImageData"/>
        </DataTypeDomain>
        <InputArrayDomain name="input_array" attribute_type="point" number_of_components="1"/>
      </InputProperty>
      <InputProperty name="Geometry" port_index="1" command="SetInputConnection">
        <ProxyGroupDomain name="groups">
          <Group name="sources"/>
          <Group name="filters"/>
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkPolyData"/>
        </DataTypeDomain>
        <Hints>
          <Optional/>
        </Hints>
        <Documentation>
          Opaque surfaces in world coordinates, ray traced with the volume (Embree): each ray
          composites the volume up to its first hit, then the surface lit by the headlight. Coloured
          by unsigned char RGB(A) point or cell scalars, white otherwise.
        </Documentation>
      </InputProperty>
      <StringVectorProperty name="SelectInputScalars" label="Scalars" command="SetInputArrayToProcess"
        number_of_elements="5" element_types="0 0 0 0 2" animateable="0">
        <ArrayListDomain name="array_list" attribute_type="Scalars" input_domain_name="input_array">
          <RequiredProperties>
            <Property name="Input" function="Input"/>
          </RequiredProperties>
        </ArrayListDomain>
        <Documentation>The point array to render.</Documentation>
      </StringVectorProperty>
      <IntVectorProperty name="ImageSize" command="SetImageSize" number_of_elements="2"
        default_values="512 512">
        <IntRangeDomain name="range" min="1 1"/>
        <Documentation>Width and height of the image in pixels.</Documentation>
      </IntVectorProperty>

      <DoubleVectorProperty name="RGBPoints" command="AddRGBPoint" clean_command="RemoveAllRGBPoints"
        repeat_command="1" number_of_elements_per_command="4" use_index="0" number_of_elements="8"
        default_values="0 0 0 0 255 1 1 1">
        <Documentation>Colour transfer function: x, r, g, b for each point.</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="ScalarOpacityPoints" command="AddScalarOpacityPoint"
        clean_command="RemoveAllScalarOpacityPoints" repeat_command="1"
        number_of_elements_per_command="2" use_index="0" number_of_elements="4"
        default_values="0 0 255 0.5">
        <Documentation>Scalar opacity transfer function: x, alpha for each point.</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="GradientOpacityPoints" command="AddGradientOpacityPoint"
        clean_command="RemoveAllGradientOpacityPoints" repeat_command="1"
        number_of_elements_per_command="2" use_index="0" number_of_elements="0">
        <Documentation>
          Gradient opacity: |gradient|, factor for each point (|gradient| in scalar units per world
          unit); the factor multiplies the scalar opacity. None (the default): opacity does not depend
          on the gradient.
        </Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="ScalarOpacityUnitDistance" command="SetScalarOpacityUnitDistance"
        number_of_elements="1" default_values="1">
        <DoubleRangeDomain name="range" min="1e-9"/>
        <Documentation>World distance over which a sample's opacity holds (as vtkVolumeProperty's).</Documentation>
      </DoubleVectorProperty>

      <IntVectorProperty name="BlendMode" command="SetBlendMode" number_of_elements="1" default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Composite"/>
          <Entry value="1" text="Maximum Intensity"/>
          <Entry value="2" text="Minimum Intensity"/>
          <Entry value="3" text="Average Intensity"/>
        </EnumerationDomain>
        <Documentation>Compositing, or an intensity projection: the transfer function (opacity as given)
          at the ray's largest, smallest or average value, as vtkVolumeMapper's blend modes.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="Shade" command="SetShade" number_of_elements="1" default_values="0">
        <BooleanDomain name="bool"/>
        <Documentation>Light the samples with a white headlight: colour = (Ambient + Diffuse |n.l|) C +
          Specular |n.l|^SpecularPower, n the normal of the trilinear field.</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="Ambient" command="SetAmbient" number_of_elements="1" default_values="0.1">
        <DoubleRangeDomain name="range" min="0" max="1"/>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="Diffuse" command="SetDiffuse" number_of_elements="1" default_values="0.7">
        <DoubleRangeDomain name="range" min="0" max="1"/>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="Specular" command="SetSpecular" number_of_elements="1" default_values="0.2">
        <DoubleRangeDomain name="range" min="0" max="1"/>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="SpecularPower" command="SetSpecularPower" number_of_elements="1"
        default_values="10">
        <DoubleRangeDomain name="range" min="0" max="128"/>
      </DoubleVectorProperty>

      <IntVectorProperty name="AutoCamera" command="SetAutoCamera" number_of_elements="1" default_values="1">
        <BooleanDomain name="bool"/>
        <Documentation>Frame the volume as ResetCamera would, looking along the camera's direction; off: use the camera below as given.</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="CameraPosition" command="SetCameraPosition" number_of_elements="3"
        default_values="0 1 0"/>
      <DoubleVectorProperty name="CameraFocalPoint" command="SetCameraFocalPoint" number_of_elements="3"
        default_values="0 0 0"/>
      <DoubleVectorProperty name="CameraViewUp" command="SetCameraViewUp" number_of_elements="3"
        default_values="0 0 1"/>
      <DoubleVectorProperty name="CameraViewAngle" command="SetCameraViewAngle" number_of_elements="1"
        default_values="30">
        <DoubleRangeDomain name="range" min="0.001" max="179"/>
      </DoubleVectorProperty>
      <IntVectorProperty name="CameraParallelProjection" command="SetCameraParallelProjection"
        number_of_elements="1" default_values="0">
        <BooleanDomain name="bool"/>
      </IntVectorProperty>
      <DoubleVectorProperty name="CameraParallelScale" command="SetCameraParallelScale"
        number_of_elements="1" default_values="1">
        <DoubleRangeDomain name="range" min="1e-9"/>
      </DoubleVectorProperty>
      <IntVectorProperty name="ClipToCameraRange" command="SetClipToCameraRange" number_of_elements="1"
        default_values="0">
        <BooleanDomain name="bool"/>
        <Documentation>Rays begin at the near plane and end at the far plane of CameraClippingRange.</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="CameraClippingRange" command="SetCameraClippingRange"
        number_of_elements="2" default_values="0.01 1000.01">
        <DoubleRangeDomain name="range" min="0 0"/>
        <Documentation>Distances of the near and far clipping planes from the camera (with ClipToCameraRange).</Documentation>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="SampleDistance" command="SetSampleDistance" number_of_elements="1"
        default_values="0">
        <DoubleRangeDomain name="range" min="0"/>
        <Documentation>World distance between samples; 0: half the smallest voxel spacing.</Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="LeafSize" command="SetLeafSize" number_of_elements="1" default_values="8">
        <IntRangeDomain name="range" min="0"/>
        <Documentation>Octree leaf edge in cells (the paper's K); 0 turns the octree off.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="EarlyRayTermination" command="SetEarlyRayTermination"
        number_of_elements="1" default_values="1">
        <BooleanDomain name="bool"/>
      </IntVectorProperty>
      <DoubleVectorProperty name="EarlyRayTerminationThreshold" command="SetEarlyRayTerminationThreshold"
        number_of_elements="1" default_values="0.998046875">
        <DoubleRangeDomain name="range" min="0" max="1"/>
      </DoubleVectorProperty>
      <IntVectorProperty name="PreIntegration" command="SetPreIntegration"
        number_of_elements="1" default_values="0">
        <BooleanDomain name="bool"/>
        <Documentation>Integrate each step's interval whole from the scalars at its ends (preintegrated
          classification), so that a coarse step keeps narrow features of the transfer function.</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="MaximumError" command="SetMaximumError" number_of_elements="1"
        default_values="0">
        <DoubleRangeDomain name="range" min="0" max="1"/>
        <Documentation>Render to an error bound instead of at one step: about the largest error per
          channel of the premultiplied RGBA (0-1 scale), each octree leaf marched at its own step, long
          where the transfer function is smooth, short at edges (replaces SampleDistance).
          0: off.</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="Background" command="SetBackground" number_of_elements="3"
        default_values="0 0 0">
        <DoubleRangeDomain name="range" min="0 0 0" max="1 1 1"/>
      </DoubleVectorProperty>
      <IntVectorProperty name="FloatOutput" command="SetFloatOutput" number_of_elements="1" default_values="0">
        <BooleanDomain name="bool"/>
      </IntVectorProperty>

      <IntVectorProperty name="BrickSize" command="SetBrickSize" number_of_elements="1" default_values="32">
        <IntRangeDomain name="range" min="1"/>
        <Documentation>Brick edge in cells for the distributed shared buffer (several ranks).</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="CacheFraction" command="SetCacheFraction" number_of_elements="1"
        default_values="0.2">
        <DoubleRangeDomain name="range" min="0" max="1"/>
        <Documentation>Each rank's cache of remote bricks, as a fraction of the volume.</Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="HostSharing" command="SetHostSharing" number_of_elements="1" default_values="1">
        <BooleanDomain name="bool"/>
        <Documentation>Ranks on one host share their bricks in one MPI shared-memory window: each brick is
          held once per host, and only bricks owned on other hosts are fetched.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="Schedule" command="SetSchedule" number_of_elements="1" default_values="2">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Contiguous"/>
          <Entry value="1" text="Interleaved"/>
          <Entry value="2" text="Stealing"/>
          <Entry value="3" text="Interleaved + stealing"/>
        </EnumerationDomain>
      </IntVectorProperty>
      <IntVectorProperty name="Traversal" command="SetPixelOrder" number_of_elements="1" default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Hilbert"/>
          <Entry value="1" text="Scan lines"/>
        </EnumerationDomain>
      </IntVectorProperty>
      <IntVectorProperty name="SegmentLength" command="SetSegmentLength" number_of_elements="1"
        default_values="256">
        <IntRangeDomain name="range" min="1"/>
      </IntVectorProperty>

      <PropertyGroup label="Transfer function">
        <Property name="RGBPoints"/>
        <Property name="ScalarOpacityPoints"/>
        <Property name="ScalarOpacityUnitDistance"/>
      </PropertyGroup>
      <PropertyGroup label="Camera">
        <Property name="AutoCamera"/>
        <Property name="CameraPosition"/>
        <Property name="CameraFocalPoint"/>
        <Property name="CameraViewUp"/>
        <Property name="CameraViewAngle"/>
        <Property name="CameraParallelProjection"/>
        <Property name="CameraParallelScale"/>
        <Property name="ClipToCameraRange"/>
        <Property name="CameraClippingRange"/>
      </PropertyGroup>
      <PropertyGroup label="Ray casting">
        <Property name="SampleDistance"/>
        <Property name="LeafSize"/>
        <Property name="EarlyRayTermination"/>
        <Property name="EarlyRayTerminationThreshold"/>
        <Property name="PreIntegration"/>
        <Property name="MaximumError"/>
        <Property name="Background"/>
        <Property name="FloatOutput"/>
      </PropertyGroup>
      <PropertyGroup label="Ranks">
        <Property name="BrickSize"/>
        <Property name="CacheFraction"/>
        <Property name="HostSharing"/>
        <Property name="Schedule"/>
        <Property name="Traversal"/>
        <Property name="SegmentLength"/>
      </PropertyGroup>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
