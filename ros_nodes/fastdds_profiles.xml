<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS defaults of every vmv node (ros_nodes.pacing.init_node points
  FASTRTPS_DEFAULT_PROFILES_FILE here unless the user set one). ROS QoS (reliable, keep-all)
  still comes from the nodes; this only shortens the reliable protocol's timers.

  Why: unpaced, a subscriber that is not scheduled for a moment misses samples at the
  transport; reliable keep-all repairs them, but only when the writer's next periodic heartbeat
  makes the reader ask, and Fast DDS's default period is 3 s. Every later sample of that topic
  waits behind the gap, so one miss stalled a 1.2 km run for up to 3 s (real-time factor 13
  instead of 38, bench/pipeline.py). With a 20 ms period a miss costs tens of milliseconds, and
  wait_for_all_acked returns as soon as the readers have everything.
-->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <data_writer profile_name="vmv_writer" is_default_profile="true">
    <times>
      <initialHeartbeatDelay><sec>0</sec><nanosec>1000000</nanosec></initialHeartbeatDelay>
      <heartbeatPeriod><sec>0</sec><nanosec>20000000</nanosec></heartbeatPeriod>
      <nackResponseDelay><sec>0</sec><nanosec>1000000</nanosec></nackResponseDelay>
    </times>
  </data_writer>
  <data_reader profile_name="vmv_reader" is_default_profile="true">
    <times>
      <heartbeatResponseDelay><sec>0</sec><nanosec>1000000</nanosec></heartbeatResponseDelay>
    </times>
  </data_reader>
</profiles>
