// Loads each file named on the command line with the OWL API (the parser Protege uses) and prints
// its OWL 2 DL profile violations, one per line, then "<file>: <n> violations".
// Run as a single-file program (Java 11+): java -cp <OWL API jars> OwlProfileCheck.java FILE...
// Exit code: 0 when every file loads with no violation, 1 when one has violations, 2 when one
// does not load at all.

import java.io.File;
import org.semanticweb.owlapi.apibinding.OWLManager;
import org.semanticweb.owlapi.model.OWLOntology;
import org.semanticweb.owlapi.model.OWLOntologyCreationException;
import org.semanticweb.owlapi.model.OWLOntologyManager;
import org.semanticweb.owlapi.profiles.OWL2DLProfile;
import org.semanticweb.owlapi.profiles.OWLProfileReport;
import org.semanticweb.owlapi.profiles.OWLProfileViolation;

public class OwlProfileCheck {
    public static void main(String[] args) {
        int status = 0;
        for (String name : args) {
            // a manager per file: the TBox and an export share the ontology IRI
            OWLOntologyManager manager = OWLManager.createOWLOntologyManager();
            try {
                OWLOntology ontology = manager.loadOntologyFromOntologyDocument(new File(name));
                OWLProfileReport report = new OWL2DLProfile().checkOntology(ontology);
                for (OWLProfileViolation v : report.getViolations()) {
                    System.out.println(name + ": " + v.toString().replace('\n', ' '));
                }
                System.out.println(name + ": " + report.getViolations().size() + " violations");
                if (!report.isInProfile()) {
                    status = Math.max(status, 1);
                }
            } catch (OWLOntologyCreationException e) {
                System.out.println(name + ": does not load: "
                        + String.valueOf(e.getMessage()).replace('\n', ' '));
                status = 2;
            }
        }
        System.exit(status);
    }
}
