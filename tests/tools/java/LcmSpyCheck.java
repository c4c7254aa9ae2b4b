// Decodes every event of the LCM logs given as arguments the way lcm-spy does: the generated
// Java types are found on the class path by lcm-spy's own scan (lcm.spy.LCMTypeDatabase, keyed
// by fingerprint), each event is decoded by the class its first eight bytes name and encoded
// again, which must give the event's bytes exactly.
//
// Usage: java -cp lcm.jar:regrasp-types.jar:lcm-spy-check.jar LcmSpyCheck LOG...
// Prints one line per event ("CHANNEL regrasp.TYPE ok", or "FAIL ...") and a last line
// "decoded N of M events"; exit status 0 when every event decodes and re-encodes, else 1.
import java.io.ByteArrayInputStream;
import java.io.ByteArrayOutputStream;
import java.io.DataInputStream;
import java.io.DataOutputStream;
import java.io.EOFException;
import java.util.Arrays;
import lcm.lcm.LCMEncodable;
import lcm.logging.Log;
import lcm.spy.LCMTypeDatabase;

public class LcmSpyCheck {
  public static void main(String[] args) throws Exception {
    LCMTypeDatabase types = new LCMTypeDatabase();
    int events = 0;
    int decoded = 0;
    for (String path : args) {
      Log log = new Log(path, "r");
      while (true) {
        Log.Event event;
        try {
          event = log.readNext();
        } catch (EOFException end) {
          break;
        }
        ++events;
        String verdict = check(types, event);
        if (verdict.endsWith(" ok")) ++decoded;
        System.out.println((verdict.endsWith(" ok") ? "" : "FAIL ") + event.channel + " " + verdict);
      }
      log.close();
    }
    System.out.println("decoded " + decoded + " of " + events + " events");
    System.exit(decoded == events && events > 0 ? 0 : 1);
  }

  private static String check(LCMTypeDatabase types, Log.Event event) {
    try {
      long fingerprint = new DataInputStream(new ByteArrayInputStream(event.data)).readLong();
      Class<?> type = types.getClassByFingerprint(fingerprint);
      if (type == null) return String.format("no type on the class path has fingerprint %016x", fingerprint);
      LCMEncodable message = (LCMEncodable) type.getConstructor(byte[].class).newInstance((Object) event.data);
      ByteArrayOutputStream bytes = new ByteArrayOutputStream();
      message.encode(new DataOutputStream(bytes));
      if (!Arrays.equals(bytes.toByteArray(), event.data))
        return type.getName() + " re-encodes to other bytes (" + bytes.size() + " against " + event.data.length + ")";
      return type.getName() + " ok";
    } catch (Exception e) {
      Throwable cause = e.getCause() != null ? e.getCause() : e;
      return "cannot decode: " + cause;
    }
  }
}
